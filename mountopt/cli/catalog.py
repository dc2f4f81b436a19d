"""``mountopt catalog``: list and show the mount types of catalogue files (DESIGN §4).

``mountopt catalog list [FILE...]`` prints a table of every type; ``mountopt catalog show TYPE``
prints all properties of one type, its full source and its force-deflection points. Without
files, every shipped catalogue is read (``catalogs/*.toml``); a file argument may also be a
shipped catalogue's name (``es``). ``--json``
writes exactly one JSON document (SI units) to stdout. A bad catalogue or an unknown type name
exits with code 2 and one ``error: ...`` line on stderr. Rendering only: no physics here.
"""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, NoReturn

import typer
from rich.console import Console
from rich.table import Table
from rich.text import Text

from ..report.terminal import SafeConsole

if TYPE_CHECKING:  # the model (pydantic, numpy) loads when a command runs, not for --help
    from mountopt.model import Catalog, ResolvedMountType

__all__ = ["DEFAULT_CATALOG_DIR", "catalog_app", "default_catalog_files", "type_to_dict"]  # noqa: F822

EXIT_BAD_INPUT = 2


def __getattr__(name: str) -> Path:
    """``DEFAULT_CATALOG_DIR``: the shipped catalogues' folder (``catalogs/`` of the source
    tree, or the installed package data), read when no catalogue file is given; found on
    first use, so that importing the CLI does not import the model (PEP 562)."""
    if name == "DEFAULT_CATALOG_DIR":
        from mountopt.model.shipped import shipped_catalog_dir

        return shipped_catalog_dir()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


SOURCE_WIDTH = 40
"""Characters of a type's source shown in the ``list`` table."""

catalog_app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    rich_markup_mode=None,  # plain help, as the top-level app
    help="List and show the mount types of catalogue files.",
)

CatalogOption = Annotated[
    list[Path] | None,
    typer.Option(
        "--catalog",
        "-c",
        help="Catalogue file (TOML); repeat for several. Default: every catalogs/*.toml.",
    ),
]
JsonOption = Annotated[
    bool, typer.Option("--json", help="Write one JSON document (SI units) to stdout.")
]


def _fail(message: str) -> NoReturn:
    SafeConsole(stderr=True, highlight=False, soft_wrap=True).print(
        f"error: {message}", markup=False
    )
    raise typer.Exit(EXIT_BAD_INPUT)


def default_catalog_files() -> list[Path]:
    """Return the catalogue files read when none is given.

    Returns
    -------
    list of pathlib.Path
        Every ``*.toml`` in :data:`DEFAULT_CATALOG_DIR`, sorted by name without the suffix
        (``es.toml`` before ``es-hardness.toml``).
    """
    from mountopt.model.shipped import shipped_catalogs

    return list(shipped_catalogs().values())


def _load(files: list[Path]) -> Catalog:
    """Load the given files, or the default ones; exit 2 on a bad catalogue."""
    from mountopt.model import InputError, load_catalogs
    from mountopt.model.shipped import shipped_catalog_dir

    if not files:
        files = default_catalog_files()
        if not files:
            _fail(f"{shipped_catalog_dir()}: no catalogue files (*.toml) found; give --catalog")
    try:
        return load_catalogs(files)
    except InputError as err:
        _fail(str(err))


def type_to_dict(mount_type: ResolvedMountType) -> dict[str, Any]:
    """Describe a resolved type as JSON-ready data, in SI units.

    Parameters
    ----------
    mount_type : ResolvedMountType
        The type.

    Returns
    -------
    dict
        The catalogue-file field names (``stiffness``, ``damping``, ``loss_factor``,
        ``rotational_stiffness``, ``rotational_damping``, ``load_range``, ``force_deflection``,
        ``dynamic_ratio``, ``shore_a``, ``price``, ``source``; resolved, so a parallel type
        carries its derived values) plus ``family``, ``catalog_file`` and ``parallel_of``
        (``{"type": name, "count": n}`` or None). Vectors are lists; absent values are None.
    """
    from mountopt.model import ResolvedMountType

    data = {f.name: getattr(mount_type, f.name) for f in dataclasses.fields(ResolvedMountType)}
    if mount_type.parallel_of is not None:
        name, count = mount_type.parallel_of
        data["parallel_of"] = {"type": name, "count": count}
    return json.loads(json.dumps(data))  # tuples -> lists


def _dump(document: Any) -> None:
    sys.stdout.write(json.dumps(document, indent=2, allow_nan=False) + "\n")


def _num(x: float) -> str:
    return f"{x:.4g}"


def _kn_per_mm(values: tuple[float, float, float]) -> str:
    return " / ".join(_num(v / 1e6) for v in values)


def _damping(t: ResolvedMountType) -> str:
    if any(t.damping):
        return " / ".join(_num(v) for v in t.damping)
    if any(t.loss_factor):
        return "η " + " / ".join(_num(v) for v in t.loss_factor)
    return "-"


def _load_range_kn(t: ResolvedMountType) -> str:
    if t.load_range is None:
        return "-"
    return f"{_num(t.load_range[0] / 1e3)} – {_num(t.load_range[1] / 1e3)}"


def _composite(t: ResolvedMountType) -> str:
    if t.parallel_of is None:
        return "-"
    return f"{t.parallel_of[1]} × {t.parallel_of[0]}"


def _optional(x: float | None) -> str:
    return "-" if x is None else _num(x)


def _truncate(text: str, width: int) -> str:
    text = " ".join(text.split())
    return text if len(text) <= width else text[: width - 1].rstrip() + "…"


def _console() -> Console:
    return SafeConsole(highlight=False, width=max(160, SafeConsole().width))


@catalog_app.command("list")
def list_types(
    files: Annotated[
        list[Path] | None,
        typer.Argument(help="Catalogue files (TOML). Default: every catalogs/*.toml."),
    ] = None,
    catalog: CatalogOption = None,
    json_output: JsonOption = False,
) -> None:
    """Table of every mount type of the catalogues."""
    cat = _load([*(files or []), *(catalog or [])])
    if json_output:
        _dump([type_to_dict(t) for t in cat])
        return
    title = f"{len(cat)} mount types from {', '.join(cat.files)}"
    table = Table(title=Text(title), title_justify="left")
    for header, justify in (
        ("name", "left"),
        ("family", "left"),
        ("stiffness x / y / z\n[kN/mm]", "right"),
        ("damping [N s/m]\nor loss factor", "right"),
        ("load range\n[kN]", "right"),
        ("Shore\nA", "right"),
        ("dynamic\nratio", "right"),
        ("curve", "left"),
        ("composite of", "left"),
        ("source", "left"),
    ):
        table.add_column(Text(header), justify=justify, no_wrap=True)  # type: ignore[arg-type]
    for t in cat:
        curve = "-" if t.force_deflection is None else f"{len(t.force_deflection)} pts"
        cells = (
            t.name,
            t.family,
            _kn_per_mm(t.stiffness),
            _damping(t),
            _load_range_kn(t),
            _optional(t.shore_a),
            _num(t.dynamic_ratio),
            curve,
            _composite(t),
            _truncate(t.source, SOURCE_WIDTH),
        )
        table.add_row(*(Text(c) for c in cells))
    console = _console()
    width = console.measure(table, options=console.options.update_width(10_000)).maximum
    if width > console.width:  # a wide table is printed whole rather than squeezed
        console = SafeConsole(highlight=False, width=width)
    console.print(table)


@catalog_app.command("show")
def show_type(
    name: Annotated[str, typer.Argument(metavar="TYPE", help="Mount type name, e.g. 'ES 3x50'.")],
    catalog: CatalogOption = None,
    json_output: JsonOption = False,
) -> None:
    """All properties of one mount type, its full source and its curve points."""
    from mountopt.model import UnknownTypeError

    cat = _load(list(catalog or []))
    try:
        t = cat.lookup(name)
    except UnknownTypeError as err:
        _fail(f"{err} (in {', '.join(cat.files)})")
    if json_output:
        _dump(type_to_dict(t))
        return
    props = Table(
        show_header=False, box=None, pad_edge=False, title=Text(t.name), title_justify="left"
    )
    props.add_column(style="bold")
    props.add_column()

    def vector(values: tuple[float, ...], unit: str) -> str:
        return "(" + ", ".join(f"{v:.6g}" for v in values) + f") {unit}"

    rows = [
        ("family", t.family),
        ("catalogue file", t.catalog_file),
        ("composite of", _composite(t)),
        ("stiffness x, y, z", f"{vector(t.stiffness, 'N/m')}  = {_kn_per_mm(t.stiffness)} kN/mm"),
        ("damping x, y, z", vector(t.damping, "N s/m")),
        ("loss factor x, y, z", vector(t.loss_factor, "")),
        ("rotational stiffness", vector(t.rotational_stiffness, "N m/rad")),
        ("rotational damping", vector(t.rotational_damping, "N m s/rad")),
        ("rotational loss factor", vector(t.loss_factor6[3:], "")),
        (
            "load range",
            "-"
            if t.load_range is None
            else f"{vector(t.load_range, 'N')}  = {_load_range_kn(t)} kN",
        ),
        ("dynamic ratio", f"{t.dynamic_ratio:.6g}"),
        ("Shore A", _optional(t.shore_a)),
        ("price", _optional(t.price)),
        (
            "force-deflection",
            "-" if t.force_deflection is None else f"{len(t.force_deflection)} points, below",
        ),
        ("source", t.source),
    ]
    for key, value in rows:
        props.add_row(Text(key), Text(value))
    console = _console()
    console.print(props)
    if t.force_deflection is not None:
        curve = Table(title="force-deflection (load axis)", title_justify="left")
        for header in ("#", "deflection [mm]", "force [kN]", "deflection [m]", "force [N]"):
            curve.add_column(Text(header), justify="right")
        for i, (d, f) in enumerate(t.force_deflection):
            curve.add_row(str(i), f"{d * 1e3:.4f}", f"{f / 1e3:.4f}", f"{d:.6g}", f"{f:.6g}")
        console.print(curve)
