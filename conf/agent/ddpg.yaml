# The paper's DDPG (Tables 4-6): actor (state) -> 1024 tanh -> 256 tanh -> 1 (pi*tanh), critic (state, phi)
# -> 256 ReLU -> 1, TD(0) gamma 0.9, soft updates tau 0.001 every update, Adam 1e-4 / 1e-3, replay 10000,
# batch 128, 500 random initial frames, noise std 0.5 * 0.995^episodes. What it sees is obs= (the paper's
# autoencoder code by default; obs=raw for Table 1's raw-grid baseline).
name: ddpg
actor_hidden: [1024, 256]
actor_activation: tanh
critic_hidden: [256]
critic_activation: relu
gamma: 0.9
tau: 0.001
target_update_every: 1
actor_lr: 1.0e-4
critic_lr: 1.0e-3
buffer_size: 10000
batch_size: 128
init_random_frames: 500
noise_std: 0.5
noise_decay: 0.995
