# No domain randomisation (the default). Events: kfa/plugins/event/, docs/config.md#domain-randomisation.
num_variants: 16
events: {}
