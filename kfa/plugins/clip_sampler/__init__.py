"""clip_sampler plugins (one per file): which clip of a motion library an episode starts on."""
