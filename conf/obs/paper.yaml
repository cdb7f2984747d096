# The paper's state: [x, y, x_t, y_t] in [-1, 1] and the 10-number code of its autoencoder (ae=paper) over
# the whole N x N grid.
kind: paper
pose: absolute
