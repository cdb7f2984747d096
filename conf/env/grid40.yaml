# The paper's random static maps at 40x40 (TASK.md defaults otherwise).
grid_size: 40
moving: false
