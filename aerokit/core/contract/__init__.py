"""What a plugin implements and sees: the interfaces, variable and parameter specs, aero data,
errors, the fields of a component's Config and CentrelineTrack. Imports nothing else of aerokit."""
