# Which clip of a motion library an episode starts on (kfa/plugins/clip_sampler/uniform.py);
# a single motion file is a library of one clip, where this changes nothing.
name: uniform
