"""Recordings, the web domain: upload and download endpoints, the service, the repository, the API schemas
and the raw store. Reading the files themselves is :mod:`gaitlab.importers`."""
