# Low-kinetic-energy sampling (method.md §3): episodes start at local minima of
# E(t) = Σ_j |q̇_ref|; failures raise the weight of their nearest preceding anchor.
name: low_kinetic_energy
alpha: 0.1  # weight added per failure
w_min: 1.0
w_max: 10.0
history_every: 500  # control steps between recorded weight snapshots (sampler.json, sampler_weights.png)
