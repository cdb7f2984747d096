# wandb, offline by default: no network, no API key; 'wandb sync' uploads later.
kind: wandb
project: aenav
mode: offline
