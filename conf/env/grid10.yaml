# The paper's random static maps at 10x10 (TASK.md defaults otherwise).
grid_size: 10
moving: false
