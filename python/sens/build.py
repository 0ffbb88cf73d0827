"""Models from Python users: a C++ model header compiled into a plugin with the installed sens SDK.

    m = sens.build_model("oscillator.hpp")          # the struct and its name are read from the header
    sens.propagate(m, "hyperdual", [1.0, 0.0], 3.0, order=2)

The header is one templated model struct (see core/include/sens/model.hpp, or README "Writing a
model"). build_model writes a three-line CMake project that calls the SDK's
`sens_add_model_plugin(<name> HEADER <file> TYPE <type>)` (find_package(sens)), configures and
builds it with the machine's CMake and compiler (argv lists, no shell), and loads the plugin by
path. The plugin is cached under the user's cache folder (`$XDG_CACHE_HOME/sens/models` or
`~/.cache/sens/models`, owner-only) by a hash of the header's bytes, the name, the type, the sens
version and ABI, and the SDK found: a second call with the same header loads it at once.
"""

from __future__ import annotations

import glob
import hashlib
import os
import re
import shutil
import stat
import subprocess
import tempfile

from . import _checks, _sens

__all__ = ["build_model", "cache_dir", "sdk_prefixes"]

_NAME = re.compile(r"static\s+constexpr\s+const\s+char\s*\*\s*name\s*=\s*\"([A-Za-z0-9_-]+)\"")
_STRUCT = re.compile(r"\b(?:struct|class)\s+([A-Za-z_]\w*)\s*(?:final\s*)?(?::[^{;]*)?\{")
_NAMESPACE = re.compile(r"\bnamespace\s+([A-Za-z_][\w:]*)\s*\{")


def cache_dir() -> str:
    """The folder build_model caches plugins in, created owner-only (0700) if missing; refused when
    it is a symbolic link, not a folder, not the user's or open to others."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    path = os.path.join(base, "sens", "models")
    os.makedirs(path, mode=0o700, exist_ok=True)
    for p in (os.path.dirname(path), path):
        st = os.lstat(p)
        if stat.S_ISLNK(st.st_mode) or not stat.S_ISDIR(st.st_mode):
            raise _checks.refuse(f"the model cache folder {p} is a symbolic link or not a folder", "plugin")
        if st.st_uid != os.getuid():
            raise _checks.refuse(f"the model cache folder {p} belongs to another user (uid {st.st_uid})", "plugin")
        if p == path and st.st_mode & 0o077:
            os.chmod(p, 0o700)
    return path


def sdk_prefixes() -> list[str]:
    """Where find_package(sens) is looked for, in order: $SENS_SDK_PREFIX (':'-separated), the
    prefix this package is installed in, and the install prefix sens was configured with (the SDK
    exists in an install only: `cmake --install build --prefix P`)."""
    out = [p for p in os.environ.get("SENS_SDK_PREFIX", "").split(":") if p]
    here = os.path.dirname(os.path.abspath(_sens.__file__))
    rel = _sens.build_info.get("python_install_dir", "")
    if rel and here.endswith(os.path.join(rel, "sens")):
        out.append(here[: -len(os.path.join(rel, "sens"))].rstrip(os.sep))
    out.append(_sens.build_info["install_prefix"])
    seen, unique = set(), []
    for p in out:
        if p and p not in seen and os.path.isdir(p):
            seen.add(p)
            unique.append(p)
    return unique


def _read_header(header) -> tuple[str, bytes]:
    if not isinstance(header, (str, os.PathLike)):
        raise _checks.refuse(f"header must be a path to a C++ header, but a {type(header).__name__} was given")
    path = os.path.abspath(os.fspath(header))
    try:
        with open(path, "rb") as f:
            return path, f.read()
    except OSError as e:
        raise _checks.refuse(f"cannot read the model header {path}: {e.strerror}", "not_found") from None


def _guess(text: str, name, type_):
    """The model's name and C++ type, read from the header unless given."""
    if name is None:
        found = _NAME.findall(text)
        if len(found) != 1:
            raise _checks.refuse(
                "cannot tell the model's name from the header (expected one `static constexpr const char* name = "
                f"\"...\";`, found {len(found)}); pass name=..."
            )
        name = found[0]
    if type_ is None:
        structs = [m for m in _STRUCT.finditer(text)]
        if len(structs) != 1:
            raise _checks.refuse(
                f"cannot tell the model's C++ type from the header ({len(structs)} structs); pass type=..."
            )
        before = text[: structs[0].start()]
        spaces = ["sens"] if "SENS_BEGIN_NAMESPACE" in before else []  # the engine's own macro
        spaces += [n.group(1) for n in _NAMESPACE.finditer(before)]
        type_ = "::".join(spaces + [structs[0].group(1)])
    if not re.fullmatch(r"[A-Za-z0-9_-]{1,64}", name):
        raise _checks.refuse(f"model name {name!r} is not a plugin name (letters, digits, '_' and '-', at most 64)")
    if not re.fullmatch(r"(::)?[A-Za-z_]\w*(::[A-Za-z_]\w*)*", type_):
        raise _checks.refuse(f"type {type_!r} is not a C++ type name")
    return name, type_


def _run(argv, what: str, log: list[str]):
    proc = subprocess.run(argv, capture_output=True, text=True, check=False)
    log.append("$ " + " ".join(argv) + "\n" + proc.stdout + proc.stderr)
    if proc.returncode != 0:
        lines = (proc.stdout + proc.stderr).splitlines()
        errors = [ln for ln in lines if "error" in ln.lower()] or lines[-15:]
        first = " | ".join(ln.strip() for ln in errors[:5])
        raise _checks.refuse(f"{what} failed (exit status {proc.returncode}): {first}", "plugin")


def build_model(header, *, name=None, type=None, rebuild=False, jobs=None, cmake=None, generator=None):
    """Compiles a model header into a plugin with the installed sens SDK and returns the loaded
    sens.Model (cached by content hash; rebuild=True builds again).

    name, type: the model's plugin name and C++ type (default: read from the header, one struct with
    `static constexpr const char* name`). jobs: parallel compile jobs (default: every core).
    cmake: the CMake executable (default: `cmake` on PATH). generator: a CMake generator (default:
    Ninja when it is on PATH). A header that does not compile raises InputError (kind "plugin")
    with the compiler's first errors; the whole log is in the cache entry's `build.log`."""
    path, content = _read_header(header)
    text = content.decode("utf-8", errors="replace")
    name, type_ = _guess(text, name, type)
    cmake = cmake or shutil.which("cmake")
    if not cmake:
        raise _checks.refuse("cmake was not found on PATH (Debian: cmake); build_model needs it", "not_found")
    prefixes = sdk_prefixes()
    key = hashlib.sha256()
    for part in (content, name.encode(), type_.encode(), _sens.__version__.encode(), str(_sens.abi_version).encode(),
                 "\0".join(prefixes).encode()):
        key.update(len(part).to_bytes(8, "little") + part)
    root = cache_dir()
    entry = os.path.join(root, f"{name}-{key.hexdigest()[:24]}")
    plugin = os.path.join(entry, f"sens-model-{name}.so")
    if os.path.isfile(plugin) and not rebuild:
        return _sens.load_model(plugin)

    work = tempfile.mkdtemp(prefix=f".build-{name}-", dir=root)
    log: list[str] = []
    try:
        src, bld = os.path.join(work, "src"), os.path.join(work, "build")
        os.makedirs(src)
        header_copy = os.path.join(src, os.path.basename(path))
        with open(header_copy, "wb") as f:  # the bytes that were hashed, whatever happens to the file now
            f.write(content)
        with open(os.path.join(src, "CMakeLists.txt"), "w") as f:
            f.write(
                "# Generated by sens.build_model.\n"
                "cmake_minimum_required(VERSION 3.24)\n"
                "project(sens_user_model LANGUAGES CXX)\n"
                "find_package(sens REQUIRED CONFIG)\n"
                f'sens_add_model_plugin({name} HEADER "{header_copy}" TYPE {type_})\n'
                # GCC makes the model's inline statics (its params, names) STB_GNU_UNIQUE: one copy
                # per process, whatever RTLD_LOCAL says, so an edited header rebuilt and loaded in the
                # same process would read the first build's values. Plain weak symbols bind locally.
                'if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")\n'
                f"  target_compile_options(sens_model_{name.replace('-', '_')} PRIVATE -fno-gnu-unique)\n"
                "endif()\n"
            )
        argv = [cmake, "-S", src, "-B", bld, "-DCMAKE_BUILD_TYPE=Release", "-DCMAKE_PREFIX_PATH=" + ";".join(prefixes)]
        gen = generator or ("Ninja" if shutil.which("ninja") else None)
        if gen:
            argv += ["-G", gen]
        _run(argv, f"configuring the model plugin '{name}' (find_package(sens) searched {', '.join(prefixes)})", log)
        _run([cmake, "--build", bld, "-j", str(jobs or os.cpu_count() or 1)], f"compiling {path}", log)
        built = glob.glob(os.path.join(bld, "**", f"sens-model-{name}.so"), recursive=True)
        if not built:
            raise _checks.refuse(f"the build of '{name}' made no sens-model-{name}.so", "plugin")
        staged = os.path.join(work, "entry")
        os.makedirs(staged)
        shutil.copy2(built[0], os.path.join(staged, f"sens-model-{name}.so"))
        shutil.copy2(header_copy, os.path.join(staged, os.path.basename(path)))
        with open(os.path.join(staged, "build.log"), "w") as f:
            f.write("\n".join(log))
        if os.path.isdir(entry):
            shutil.rmtree(entry)
        try:
            os.rename(staged, entry)  # atomic: a reader sees no entry or a whole one
        except OSError:
            if not os.path.isfile(plugin):  # not another process's identical entry
                raise
    except _sens.InputError as e:
        logfile = os.path.join(work, "build.log")
        with open(logfile, "w") as f:
            f.write("\n".join(log))
        raise _checks.refuse(f"{e} (the whole log: {logfile})", getattr(e, "kind", "plugin")) from None
    except Exception:
        shutil.rmtree(work, ignore_errors=True)
        raise
    else:
        shutil.rmtree(work, ignore_errors=True)
    return _sens.load_model(plugin)
