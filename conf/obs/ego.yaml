# The code of an egocentric patch around the robot's cell (beyond the border = occupied), from its own
# autoencoder (ae=ego), whose patch size this reads. Not in the paper.
defaults:
  - override /ae@_global_.ae: ego

kind: ego
patch_size: ${ae.patch_size}
pose: absolute
