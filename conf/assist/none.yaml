# No training assist (the default, and every row of the paper). kfa.env.assist, docs/recovery.md.
{}
