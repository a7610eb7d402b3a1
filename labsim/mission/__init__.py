"""Team missions: configuration, the discrete-event runner, the host, outputs and pictures."""
