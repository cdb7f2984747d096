# TD3 (TorchRL's TD3Loss: twin critics, target smoothing 0.2 clipped at 0.5, actor and targets every 2nd update):
# 128-128 ReLU nets, gamma 0.99, constant exploration std 0.25. What it sees (obs=), how it acts and is rewarded
# (env.action, env.reward) are chosen apart: experiment=local_td3 pins the whole navigating run. Not the paper.
name: td3
actor_hidden: [128, 128]
actor_activation: relu
critic_hidden: [128, 128]
critic_activation: relu
gamma: 0.99
tau: 0.005
actor_lr: 3.0e-4
critic_lr: 3.0e-4
buffer_size: 200000
batch_size: 256
init_random_frames: 5120
noise_std: 0.25
noise_decay: 1.0
policy_noise: 0.2
noise_clip: 0.5
policy_delay: 2
