"""nfdi's DNF controller outside Python: a C++ library with a C interface, and its Python side.

- :func:`write_data_directory`: the versioned data directory the library reads for one arm's
  DNF controller (docs/src/deploy.md);
- :func:`build_library`: the library and its test programs, built with CMake against the
  Pinocchio nfdi runs on, cached by a hash of the sources;
- :class:`CppDNFController`: the library's step as an nfdi Controller (``ctypes``), to run it
  in nfdi's own loop beside the Python law.

The C++ sources ship with nfdi as package files (``nfdi/deploy/cpp``: ``include/nfdi/dnf.h``,
``src``, ``CMakeLists.txt``); docs/src/deploy.md documents the file format and the C
interface.
"""

from nfdi.deploy.build import BuildError, BuildUnavailable, CppBuild, build_library
from nfdi.deploy.controller import CppDNFController
from nfdi.deploy.data_file import FORMAT_VERSION, data_document, write_data_directory

__all__ = ["FORMAT_VERSION", "BuildError", "BuildUnavailable", "CppBuild", "CppDNFController",
           "build_library", "data_document", "write_data_directory"]
