"""ABB Externally Guided Motion (EGM): the protocol, the safety filter, the 250 Hz bridge
process, the `EgmAbbDriver` station device and the controller-side emulator."""
