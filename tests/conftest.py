"""One torch thread per test process: ``make test`` runs two xdist workers on two cores, and each
worker's default of one intra-op thread per core would put four busy threads on two cores (OpenMP
threads that spin-wait for each other then slow every large op several-fold). Tests that time or
train in a subprocess set their own threads."""

import torch

torch.set_num_threads(1)
