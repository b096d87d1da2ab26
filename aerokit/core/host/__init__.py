"""The plugin host: hook specifications, discovery through entry points, the registry of
components and the track search path. Imports only :mod:`..contract`."""
