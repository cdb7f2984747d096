# The raw egocentric patch (patch_size x patch_size cells around the robot's cell, beyond the border = occupied)
# and the goal relative to the robot: nothing to train, the RL loss learns the features. obs.history=2 adds the
# previous step's patch, obs.visits=true the episode's visit counts around the robot. Not in the paper.
kind: local
patch_size: 11
pose: relative
history: 1
visits: false
