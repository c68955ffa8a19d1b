"""The package's version: the library's (CMakeLists.txt project VERSION, sinew_version())."""
__version__ = "0.1.0"
