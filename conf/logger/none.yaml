# No experiment tracker: numbers go to the run folder (metrics.json, train/metrics.jsonl).
name: none
