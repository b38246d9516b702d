"""OptiTrack NatNet: our own tolerant frame parser, the `NatNetOptiTrack` pose source and
the Motive-side streamer used by the emulator."""
