"""The one validation layer: every entry point checks its inputs here before any work starts.

``python -m scenarios run``/``all``/``sweep`` and the Python API (:func:`scenarios.run`,
:func:`scenarios.studies.sweep.run`) call these checks first, so that a bad input is refused in
one line (exit status 2 on the command line) and nothing is written:

* :func:`output_directory` -- ``--out`` is a folder that can be created and written to;
* :func:`text_file` -- an input file exists, is readable and decodes as UTF-8;
* :func:`scheduler_address` -- ``--scheduler`` is ``SCHEME://HOST:PORT`` (or ``HOST:PORT``)
  with a known scheme and a port in 1..65535;
* :func:`tyre_variant` -- ``NAME@quantity=factor,...`` names only quantities the tyre varies
  (typifying quantities and scaling factors), each with a positive finite number;
* :func:`setup` -- the vehicle and tyres of a run resolve; :func:`scenario_inputs` adds the
  scenario's own check (``@scenario(check=...)``) of parameters that depend on them;
* :func:`sweep_spec` -- a sweep spec's factors are > 0 and finite and its vehicle and tyres
  exist (checked once, before the first case).

Each check raises the package's own error (ScenarioError, or TyreError for a tyre variant) with a
message that names the bad value and what was expected.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

from scenarios.errors import ScenarioError

__all__ = ["output_directory", "text_file", "scheduler_address", "tyre_variant", "setup",
           "scenario_inputs",
           "sweep_spec", "tyre_levels", "clean_stale_temporaries", "DASK_SCHEMES",
           "RESERVED_VARIANT_NAMES"]

# the schemes of distributed.comm.registry (used when Dask is not installed)
DASK_SCHEMES = ("inproc", "tcp", "tls", "ucx", "ws", "wss")
# keyword arguments of Tyre.variant that are not factors: refused in NAME@... variants
RESERVED_VARIANT_NAMES = ("name", "scaling", "load_sensitivity_reference_n")


# --------------------------------------------------------------------------------------------
# Paths

def output_directory(out, option: str = "--out") -> Path:
    """Create ``out`` (with parents) and check it is a writable folder; ScenarioError otherwise."""
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise ScenarioError(f"{option} {out}: is a file, not a folder; expected a folder that "
                            f"can be created or written to")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise ScenarioError(f"{option} {out}: cannot create the output folder "
                            f"({error.strerror or error}); expected a folder that can be "
                            f"created or written to") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise ScenarioError(f"{option} {out}: the output folder is not writable; expected a "
                            f"folder that can be created or written to")
    return path


def text_file(path, what: str = "input file") -> str:
    """The text of a UTF-8 file; ScenarioError naming the file if it is missing, unreadable or
    not UTF-8."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such {what}") from None
    except IsADirectoryError:
        raise ScenarioError(f"{path}: is a folder; expected a {what}") from None
    except OSError as error:
        raise ScenarioError(f"{path}: cannot read the {what} ({error.strerror or error})") \
            from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise ScenarioError(f"{path}: not a UTF-8 text file ({error.reason} at byte "
                            f"{error.start}); expected a UTF-8 {what}") from None


def clean_stale_temporaries(folder, pattern: str = ".*.tmp") -> list[Path]:
    """Remove temporary files ``.TARGET.PID.XXXX.tmp`` left in ``folder`` by a killed write:
    those of a process that no longer runs (or of an unknown one); returns the removed paths."""
    removed = []
    folder = Path(folder)
    if not folder.is_dir():
        return removed
    for stale in folder.glob(pattern):
        pid = _owner(stale.name)
        if pid is not None and pid != os.getpid() and _alive(pid):
            continue   # another process writing now
        if pid == os.getpid():
            continue
        try:
            stale.unlink()
            removed.append(stale)
        except OSError:
            pass
    return removed


def temporary_prefix(target: Path) -> str:
    """The prefix of a temporary file for target: ``.NAME.PID.`` (see clean_stale_temporaries)."""
    return f".{Path(target).name}.{os.getpid()}."


def _owner(name: str) -> int | None:
    match = re.search(r"\.(\d+)\.[^.]*\.tmp$", name)
    return int(match.group(1)) if match else None


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    except OSError:
        return False
    return True


# --------------------------------------------------------------------------------------------
# Addresses

_PORT = r"(?P<port>[^:/\[\]]*)"
_HOST = r"(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.\-]+)"
_ADDRESS = re.compile(rf"^{_HOST}:{_PORT}$")


def _schemes() -> tuple[str, ...]:
    try:
        from distributed.comm.registry import backends
        return tuple(sorted(backends))
    except Exception:  # noqa: BLE001 - Dask not installed (the executor then says so)
        return DASK_SCHEMES


def scheduler_address(address):
    """A Dask scheduler address checked: ``SCHEME://HOST:PORT`` or ``HOST:PORT`` (tcp), the
    scheme one of Dask's (tcp, tls, inproc, ...), the port an integer in 1..65535; ``inproc://``
    addresses are taken as given. None and a dask.distributed.Client pass unchanged."""
    if address is None or not isinstance(address, str):
        return address
    text = address.strip()
    expected = "expected SCHEME://HOST:PORT such as tcp://127.0.0.1:8786"
    if not text:
        raise ScenarioError(f"--scheduler {address!r}: empty; {expected}")
    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "tcp", text
    known = _schemes()
    if scheme not in known:
        raise ScenarioError(f"--scheduler {address!r}: unknown scheme {scheme!r}; expected one "
                            f"of {', '.join(known)}, as in tcp://127.0.0.1:8786")
    if scheme == "inproc":
        if not rest:
            raise ScenarioError(f"--scheduler {address!r}: an inproc address needs its path, "
                                f"e.g. inproc://192.168.1.2/1234/1")
        return text
    match = _ADDRESS.match(rest)
    if not match:
        raise ScenarioError(f"--scheduler {address!r}: {rest!r} is not HOST:PORT; {expected}")
    port = match.group("port")
    if not port.isdigit() or not 1 <= int(port) <= 65535:
        raise ScenarioError(f"--scheduler {address!r}: port {port!r} is not an integer in "
                            f"1..65535; {expected}")
    return text


# --------------------------------------------------------------------------------------------
# Tyres and vehicles

def tyre_variant(text: str, loaded=None):
    """(base name, {quantity: factor}) of ``NAME@quantity=factor,...``; TyreError naming a
    reserved, unknown or non-numeric field and the valid names. ``loaded`` is the base tyre
    (loaded here when not given)."""
    import tyre
    base, sep, spec = str(text).partition("@")
    if not sep:
        return base, {}
    if loaded is None:
        loaded = tyre.load(base)
    valid = tuple(loaded.variant_quantities())
    shown = _valid_names(valid)
    factors: dict[str, float] = {}
    if not spec.strip():
        raise tyre.TyreError(f"tyre variant {text!r}: nothing after '@'; expected "
                             f"{base}@QUANTITY=FACTOR,... with QUANTITY one of {shown}")
    for item in spec.split(","):
        key, eq, number = (part.strip() for part in item.partition("="))
        if not eq or not key:
            raise tyre.TyreError(f"tyre variant {text!r}: {item.strip()!r} is not "
                                 f"QUANTITY=FACTOR; QUANTITY one of {shown}")
        if key in RESERVED_VARIANT_NAMES or key not in valid:
            what = "is reserved (not a factor)" if key in RESERVED_VARIANT_NAMES else \
                "is not a quantity of this tyre"
            raise tyre.TyreError(f"tyre variant {text!r}: field {key!r} {what}; expected one of "
                                 f"{shown}")
        try:
            factor = float(number)
        except ValueError:
            factor = math.nan
        if not math.isfinite(factor) or factor <= 0:
            raise tyre.TyreError(f"tyre variant {text!r}: {key} = {number!r} is not a number; "
                                 f"expected a finite factor > 0 (1 = the tyre as loaded)"
                                 if math.isnan(factor) else
                                 f"tyre variant {text!r}: {key} = {number!r}; expected a finite "
                                 f"factor > 0 (1 = the tyre as loaded)")
        if key in factors:
            raise tyre.TyreError(f"tyre variant {text!r}: {key} is given twice")
        factors[key] = factor
    return base, factors


def _valid_names(valid) -> str:
    """The valid variant names, short: the named quantities, then the coefficient pattern."""
    plain = [v for v in valid if "." not in v]
    dotted = [v for v in valid if "." in v]
    text = ", ".join(plain)
    if dotted:
        kinds = sorted({v.split(".", 1)[0] for v in dotted})
        text += f" or a coefficient such as {dotted[0]} ({'|'.join(kinds)}.NAME)"
    return text


def setup(chosen, uses_vehicle: bool = True):
    """Resolve a run's vehicle and tyres once (a bad file, name or variant is refused here,
    before the scenario starts); returns the setup."""
    if uses_vehicle:
        chosen.parameters()
    else:
        chosen.tyre_object()
    return chosen


def scenario_inputs(entry, chosen, parameters):
    """A run's inputs: its vehicle and tyres (:func:`setup`), then the scenario's own check of
    parameters that depend on them (``@scenario(check=...)``: a load beyond the tyre's range)."""
    setup(chosen, entry.uses_vehicle)
    if entry.check is not None:
        entry.check(chosen, parameters)
    return parameters


# --------------------------------------------------------------------------------------------
# Sweep specs

def sweep_spec(spec) -> None:
    """The fields of a parsed spec that need the vehicle and tyres themselves: every tyre factor
    > 0 and finite, the vehicle file and the tyres resolvable. ScenarioError naming the key;
    nothing has run yet."""
    from scenarios.studies.factors import TYRE_TARGETS
    where = spec.source
    for index, p in enumerate(spec.parameters):
        if p.target not in TYRE_TARGETS:
            continue
        values = p.levels or (p.low, p.high)
        for value in values:
            if not (math.isfinite(value) and value > 0):
                raise ScenarioError(f"{where}: parameter[{index}] {p.name} = {value!r}; a tyre "
                                    f"factor must be finite and > 0 (1 = the tyre as loaded)")
    if ":" in spec.scenario and spec.vehicle == "midsize_sedan" and \
            spec.front_tyre == spec.rear_tyre == "vehicle":
        return   # a custom scenario on the defaults: nothing to resolve
    params = load_vehicle(spec.vehicle, spec.front_tyre, spec.rear_tyre, where)
    tyre_levels(spec, params)
    # vehicle.FIELD levels are the cases' own: one the vehicle refuses is a failed case with its
    # reason (the rest of the sweep runs), as sweep.cases.grouped records it


def tyre_levels(spec, params) -> None:
    """Each tyre factor's smallest and largest level, alone, gives a tyre (Tyre.variant refuses
    a factor that breaks the tyre's laws, e.g. bakker1987 peak = 10: its peak slips beyond
    lock); ScenarioError naming the parameter, the level and the valid range. Combinations of
    levels are the cases' own (a failed case with its reason)."""
    import tyre
    axles = {"front": (params.tyre_front,), "rear": (params.tyre_rear,),
             "tyres": (params.tyre_front, params.tyre_rear)}
    for index, p in enumerate(spec.parameters):
        for t in axles.get(p.target, ()):
            if p.quantity not in t.variant_quantities():
                continue                 # named by the spec's quantity check
            values = p.levels or (p.low, p.high)
            for value in (min(values), max(values)):
                try:
                    t.variant(**{p.quantity: float(value)})
                except tyre.TyreError as error:
                    raise ScenarioError(f"{spec.source}: parameter[{index}] {p.name} = "
                                        f"{value!r}: {error}") from None


def one_line(error: BaseException) -> str:
    """An exception as one line: its type and the first line of its message."""
    text = str(error).strip().splitlines()
    return f"{type(error).__name__}: {text[0] if text else ''}".strip()


OCP_CAR = "vd_ocp_1_car"   # a sweep's name for scenarios.ocp.models.vd_ocp_1_car()


def load_vehicle(vehicle_name: str, front_tyre: str, rear_tyre: str, where: str):
    """vehicle.VehicleParameters of a spec with its tyres ("vehicle": the vehicle file's own);
    ``OCP_CAR`` is the VD-OCP-1 car on the project's parameters; a bad vehicle or tyre is a
    one-line ScenarioError."""
    import vehicle
    own = lambda name: None if name == "vehicle" else name  # noqa: E731
    try:
        if vehicle_name == OCP_CAR:   # the VD-OCP-1 car on the project's parameters
            from scenarios.ocp.models import vd_ocp_1_car
            base = vd_ocp_1_car()
        else:
            base = vehicle.load(vehicle_name)
        return base.with_tyres(front=own(front_tyre), rear=own(rear_tyre))
    except Exception as error:  # noqa: BLE001 - a VehicleError or TyreError: bad spec input
        raise ScenarioError(f"{where}: {one_line(error)}") from None
