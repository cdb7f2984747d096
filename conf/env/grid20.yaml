# The paper's random static maps at 20x20 (TASK.md defaults otherwise).
grid_size: 20
moving: false
