"""Files: H5MD trajectories and observables, checkpoints."""
