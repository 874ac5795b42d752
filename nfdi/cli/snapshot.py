"""``nfdi snapshot RESULT.npz -o run.html`` — an offline 3-D HTML replay of a saved run.

The robot is rebuilt from the source the Result carries (``Robot.from_source``), or loaded
from ``--robot``. Meshes are read only from folders the user names (``--robot``'s URDF
folder, ``--package-dir``, the installed robot packages), never from folders the Result file
names: a Result alone draws a URDF arm without its meshes and says so. Other
sub-commands (``reproduce``, ``simulate``) offer ``--html`` through :func:`add_html_arguments`
and :func:`write_html`.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

__all__ = ["add_html_arguments", "check_html_path", "register", "run", "write_html"]


def add_html_arguments(parser: argparse.ArgumentParser, *, flag: str = "--html") -> None:
    """Add ``--html PATH`` and the snapshot options to another sub-command's parser.

    Adds ``--html`` (dest ``html``, default None: no snapshot), ``--html-fps``,
    ``--html-max-mb``, ``--no-ghost`` and ``--no-traces``; pass the parsed arguments and the
    Result to :func:`write_html`.
    """
    parser.add_argument(flag, dest="html", default=None, metavar="PATH",
                        help="also write an offline 3-D HTML snapshot of the run to PATH")
    _add_options(parser, prefix="html-")


def _add_options(parser: argparse.ArgumentParser, *, prefix: str = "") -> None:
    parser.add_argument(f"--{prefix}fps", dest="html_fps", type=float, default=30.0, metavar="FPS",
                        help="animation frames per second before thinning (default 30)")
    parser.add_argument(f"--{prefix}max-mb", dest="html_max_mb", type=float, default=20.0,
                        metavar="MB",
                        help="size budget of the HTML file in MB (10^6 bytes; default 20)")
    parser.add_argument("--no-ghost", dest="html_ghost", action="store_false",
                        help="do not draw the desired pose as a translucent ghost arm")
    parser.add_argument("--no-traces", dest="html_traces", action="store_false",
                        help="do not draw the end-effector paths")
    parser.add_argument("--error-bars", dest="html_error_bars", action="store_true",
                        help="overlay one bar per joint of the tracking error |e(t)|")


def write_html(result: Any, args: argparse.Namespace, *, robot: Any = None,
               path: str | Path | None = None) -> Any:
    """Write the snapshot asked for by ``args`` (from :func:`add_html_arguments`).

    Args:
        result: the Result to render.
        args: parsed arguments holding ``html`` (or ``path``), ``html_fps``, ``html_max_mb``,
            ``html_ghost``, ``html_traces``.
        robot: the robot to draw (default: rebuilt from ``result.meta``).
        path: output path overriding ``args.html``.

    Returns:
        The :class:`nfdi.viz.meshcat_html.Snapshot`, or None when no path was asked for.
    """
    from nfdi.errors import ConfigError
    from nfdi.viz.meshcat_html import snapshot

    out = path if path is not None else getattr(args, "html", None)
    if out is None:
        return None
    max_mb = float(getattr(args, "html_max_mb", 20.0))
    if not max_mb > 0:
        raise ConfigError(f"--max-mb must be > 0, got {max_mb}")
    info = snapshot(result, out, robot=robot, fps=float(getattr(args, "html_fps", 30.0)),
                    ghost=bool(getattr(args, "html_ghost", True)),
                    traces=bool(getattr(args, "html_traces", True)),
                    error_bars=bool(getattr(args, "html_error_bars", False)),
                    max_bytes=int(max_mb * 1e6))
    print(f"wrote {info.path} ({info.bytes / 1e6:.2f} MB, {info.frames} frames at "
          f"{info.fps:.3g} fps over {info.duration:.1f} s)", file=sys.stderr)
    return info


def check_html_path(path: str | Path | None, out_dir: str | Path | None = None) -> None:
    """ConfigError when the snapshot asked for cannot be written: its folder is missing (and
    is not ``out_dir``, which the command creates) or it names a folder (checked before a
    run, so that the run is not lost to the path)."""
    from nfdi.errors import ConfigError

    if path is None:
        return
    out = Path(path)
    if out.is_dir():
        raise ConfigError(f"cannot write the snapshot to '{out}': it is a folder (give "
                          "--html a file name, e.g. run.html)")
    created = out_dir is not None and out.parent.resolve() == Path(out_dir).resolve()
    if not (out.parent.is_dir() or created):
        raise ConfigError(f"cannot write the snapshot to '{out}': the folder "
                          f"'{out.parent}' does not exist")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``snapshot`` sub-command."""
    p = sub.add_parser(
        "snapshot", help="write an offline 3-D HTML replay of a saved run",
        description="Write a single self-contained HTML file (meshcat viewer inlined, no "
        "network) that replays a saved Result: the arm, the desired pose as a ghost and the "
        "end-effector paths. Append '#t=SECONDS' to the file's URL to open it paused.")
    p.add_argument("result", help="a Result saved by nfdi (.npz)")
    p.add_argument("-o", "--output", default=None,
                   help="the HTML file to write (default: RESULT with .html)")
    p.add_argument("--robot", default=None, metavar="ROBOT",
                   help="draw this robot (two_link, an example-robot-data name or a URDF "
                   "path) instead of the one rebuilt from the Result")
    p.add_argument("--package-dir", dest="package_dirs", action="append", default=[],
                   metavar="DIR", help="a folder meshes may be read from (package:// "
                   "lookups; repeatable); the Result's own folders are never used")
    _add_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Load ``args.result`` and write its snapshot; returns 0."""
    from nfdi.sim import Result
    from nfdi.viz.meshcat_html import robot_from_result

    result = Result.load(args.result)
    dirs = list(getattr(args, "package_dirs", []) or [])
    if getattr(args, "robot", None):
        from nfdi.cli._robot_arg import resolve_robot

        robot = resolve_robot(args.robot, package_dirs=dirs)
    else:
        robot = robot_from_result(result, package_dirs=dirs)
    out = args.output or str(Path(args.result).with_suffix(".html"))
    info = write_html(result, args, robot=robot, path=out)
    print(info.path)
    return 0
