# No autoencoder: the raw flattened N x N grid goes into the observation (the paper's Table 1 baseline).
kind: none
grid_size: ${oc.select:env.grid_size,40}
