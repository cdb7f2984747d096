# The obstacle forecaster (aenav.forecast): a dilated CNN over the last 8 grids, trained on the task
# core's own moving obstacles (scatter maps, v_max drawn in [0.25, 1] m/s per batch).
depth: 8
horizon: 3
channels: 32
dilations: [1, 2, 4, 8]
velocity_bank: 0
grid_size: 40
map_kind: scatter
v_max_low: 0.25
v_max_high: 1.0
speed_mix: 1
sequences: 64
sequence_steps: 60
refresh_every: 100
updates: 6000
batch_size: 32
lr: 1.0e-3
lr_final: 3.0e-4
seed: 0
threads: 1
