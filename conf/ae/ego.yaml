# An egocentric patch (patch_size x patch_size cells around the robot's cell; cells beyond the border
# count as occupied) compressed by its own stacked autoencoder. Not in the paper: sizes are ours.
kind: ego
patch_size: 15
hidden: [256]
code_size: 32
n_maps: 100000
test_fraction: 0.2
epochs: 30
lr: 1.0e-3
batch_size: 64
