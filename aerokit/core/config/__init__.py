"""The run configuration: the TOML document (extends, origins), its schema, loading and
validation into one immutable RunConfig, key paths and the TOML writer. Imports only :mod:`..contract`."""
