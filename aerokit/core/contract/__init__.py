"""What a plugin implements and sees: the interfaces, variable and parameter specs, aero data,
errors, the fields of a component's Config, CentrelineTrack and the formulas plugins share.
Imports nothing else of aerokit."""
