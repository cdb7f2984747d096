# The paper's Table 1 baseline: [x, y, x_t, y_t] in [-1, 1] and the raw flattened N x N grid; nothing to train.
kind: raw
pose: absolute
