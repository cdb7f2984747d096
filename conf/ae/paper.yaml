# The paper's stacked autoencoder (Tables 2-3): 1600 -> 100 ReLU -> 10 ReLU -> 100 ReLU -> 1600,
# NAdam lr 1e-4, MSE, 100 epochs, on 100k random maps (80/20 split).
kind: paper
hidden: [100]
code_size: 10
n_maps: 100000
test_fraction: 0.2
epochs: 100
lr: 1.0e-4
batch_size: 32
