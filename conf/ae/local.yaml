# The raw egocentric patch (patch_size x patch_size cells around the robot's cell, beyond the border = occupied)
# and the goal relative to the robot: nothing to train, the RL loss learns the features. Not in the paper.
kind: local
grid_size: ${oc.select:env.grid_size,40}
patch_size: 11
pose: relative
history: 1
