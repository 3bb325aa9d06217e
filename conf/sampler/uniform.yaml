# t0 ~ U{0..T-1}
name: uniform
