# 40x40 maps whose obstacles move, up to 1 m/s (the paper's dynamic environment).
grid_size: 40
moving: true
v_max: 1.0
