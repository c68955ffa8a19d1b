"""ctypes declarations of include/sinew/sinew.h and the search for libsinew.so."""

import ctypes
import os

# sinew_status values, as in the header.
OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4
STATUS_NAMES = {OK: "OK", WARNING: "WARNING", DISCARD: "DISCARD", ERROR: "ERROR", FATAL: "FATAL"}

_c_double_p = ctypes.POINTER(ctypes.c_double)


def _candidates():
    """Where libsinew.so may be, in order: $SINEW_LIBRARY; beside this package (where
    `cmake --install` puts a copy); the build tree of the checkout the package sits in
    (python/sinew -> build/); the dynamic loader's own search (LD_LIBRARY_PATH, ldconfig)."""
    env = os.environ.get("SINEW_LIBRARY")
    if env:
        yield env
        return
    here = os.path.dirname(os.path.abspath(__file__))
    yield os.path.join(here, "libsinew.so")
    root = os.path.dirname(os.path.dirname(here))  # python/sinew -> repository root
    for build in ("build", "build-release"):
        yield os.path.join(root, build, "libsinew.so")
    yield "libsinew.so"


def find_library():
    """Path of the shared library to load (the first candidate that exists)."""
    tried = []
    for path in _candidates():
        if os.path.sep not in path or os.path.exists(path):
            return path
        tried.append(path)
    raise OSError("libsinew.so not found (set SINEW_LIBRARY); tried: " + ", ".join(tried))


def _declare(lib):
    c_int, c_char_p, c_void_p, c_double, c_size_t, c_long = (
        ctypes.c_int, ctypes.c_char_p, ctypes.c_void_p, ctypes.c_double, ctypes.c_size_t,
        ctypes.c_long)
    pp = ctypes.POINTER(c_void_p)
    sig = {
        "sinew_version": (c_char_p, []),
        "sinew_status_name": (c_char_p, [c_int]),
        "sinew_model_load_ex": (c_int, [c_char_p, c_char_p, pp, c_char_p, c_size_t]),
        "sinew_model_free": (None, [c_void_p]),
        "sinew_num_states": (c_int, [c_void_p]),
        "sinew_num_inputs": (c_int, [c_void_p]),
        "sinew_num_outputs": (c_int, [c_void_p]),
        "sinew_num_available_outputs": (c_int, [c_void_p]),
        "sinew_num_constraints": (c_int, [c_void_p]),
        "sinew_output_feedthrough": (c_int, [c_void_p]),
        "sinew_state_name": (c_char_p, [c_void_p, c_int]),
        "sinew_input_name": (c_char_p, [c_void_p, c_int]),
        "sinew_output_name": (c_char_p, [c_void_p, c_int]),
        "sinew_available_output_name": (c_char_p, [c_void_p, c_int]),
        "sinew_state_index": (c_int, [c_void_p, c_char_p]),
        "sinew_input_index": (c_int, [c_void_p, c_char_p]),
        "sinew_output_index": (c_int, [c_void_p, c_char_p]),
        "sinew_instance_new": (c_int, [c_void_p, pp]),
        "sinew_instance_free": (None, [c_void_p]),
        "sinew_last_error": (c_char_p, [c_void_p]),
        "sinew_initial_states": (c_int, [c_void_p, c_double, _c_double_p]),
        "sinew_equilibrate": (c_int, [c_void_p, c_double, _c_double_p, _c_double_p]),
        "sinew_derivatives": (c_int, [c_void_p, c_double, _c_double_p, _c_double_p, _c_double_p]),
        "sinew_outputs": (c_int, [c_void_p, c_double, _c_double_p, _c_double_p, _c_double_p]),
        "sinew_project": (c_int, [c_void_p, c_double, _c_double_p, c_double]),
        "sinew_project_ex": (c_int, [c_void_p, c_double, _c_double_p, c_double, c_double]),
        "sinew_num_derivative_calls": (c_long, [c_void_p]),
        "sinew_controls_load": (c_int, [c_char_p, c_void_p, pp, c_char_p, c_size_t]),
        "sinew_controls_free": (None, [c_void_p]),
        "sinew_controls_num": (c_int, [c_void_p]),
        "sinew_controls_name": (c_char_p, [c_void_p, c_int]),
        "sinew_controls_num_nodes": (c_int, [c_void_p, c_int]),
        "sinew_controls_nodes": (c_int, [c_void_p, c_int, _c_double_p, _c_double_p]),
        "sinew_controls_use_steps": (c_int, [c_void_p, c_int]),
        "sinew_controls_extrapolate": (c_int, [c_void_p, c_int]),
        "sinew_storage_load": (c_int, [c_char_p, pp, c_char_p, c_size_t]),
        "sinew_storage_free": (None, [c_void_p]),
        "sinew_storage_num_rows": (c_int, [c_void_p]),
        "sinew_storage_num_columns": (c_int, [c_void_p]),
        "sinew_storage_column_name": (c_char_p, [c_void_p, c_int]),
        "sinew_storage_row": (c_int, [c_void_p, c_int, _c_double_p]),
        "sinew_storage_in_degrees": (c_int, [c_void_p]),
        "sinew_storage_name": (c_char_p, [c_void_p]),
        "sinew_storage_version": (c_int, [c_void_p]),
        "sinew_storage_declared_rows": (c_int, [c_void_p]),
        "sinew_storage_num_comments": (c_int, [c_void_p]),
        "sinew_storage_comment": (c_char_p, [c_void_p, c_int]),
        "sinew_linearize": (c_int, [c_void_p, c_double, _c_double_p, _c_double_p] +
                            [_c_double_p] * 4),
        "sinew_linearize_reduced": (c_int, [c_void_p, c_double, _c_double_p, _c_double_p] +
                                    [_c_double_p] * 4),
        "sinew_reduced_basis": (c_int, [c_void_p, c_double, _c_double_p, _c_double_p,
                                        ctypes.POINTER(c_int), ctypes.POINTER(c_int),
                                        _c_double_p]),
    }
    for name, (restype, argtypes) in sig.items():
        fn = getattr(lib, name)
        fn.restype = restype
        fn.argtypes = argtypes
    return lib


_lib = None
_lib_path = None


def library():
    """The loaded library (loaded on first use; immutable afterwards)."""
    global _lib, _lib_path
    if _lib is None:
        path = find_library()
        try:
            handle = ctypes.CDLL(path)
        except OSError as e:
            tried = [p for p in _candidates() if p != path]
            raise OSError("cannot load %s (%s); set SINEW_LIBRARY to libsinew.so%s" % (
                path, e, "; also tried: " + ", ".join(tried) if tried else "")) from None
        _lib = _declare(handle)
        _lib_path = path
    return _lib


def library_path():
    library()
    return _lib_path


def load_file(kind, path, *extra):
    """Reads a file with sinew_<kind>_load (kind "controls" or "storage"): the handle, or a
    ValueError with the library's message (naming the file, line and value). A file that cannot
    be opened raises the OSError open() gives."""
    path = os.fspath(path)
    open(path, "rb").close()
    lib = library()
    handle = ctypes.c_void_p()
    err = ctypes.create_string_buffer(4096)
    status = getattr(lib, "sinew_%s_load" % kind)(path.encode(), *extra, ctypes.byref(handle),
                                                   err, len(err))
    if status != OK or not handle:
        raise ValueError(err.value.decode(errors="replace") or "%s: cannot read" % path)
    return lib, handle


def doubles(n):
    """A ctypes array of n doubles and its pointer type, for the ABI's copying calls."""
    return (ctypes.c_double * max(n, 1))()
