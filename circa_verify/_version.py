"""The version of circa_verify, in a module of its own: the certificate
writer and the CI reports name it, and importing it from the package
itself would make every such module depend on the whole public API."""

__version__ = "0.1.0"
