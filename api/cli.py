"""The ``unfasten`` command line: one typer app, sub-commands registered explicitly.

Exit codes: 0 success (hand-overs included), 1 the job ran but did not finish, 2 usage or input errors.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import typer

from api.commands import bench as bench_commands
from api.commands import campaign as campaign_commands
from api.commands import models as models_commands
from api.commands import plan as plan_commands
from api.commands import rehearse as rehearse_commands
from api.commands import replay as replay_commands
from api.commands import run as run_commands
from api.commands import serve as serve_commands
from api.commands import train as train_commands

app = typer.Typer(
    name="unfasten",
    help="Neurosymbolic PDDL task planner that unfastens battery-pack screws and nuts.",
    no_args_is_help=True,
    add_completion=True,
    pretty_exceptions_enable=False,
)
bench = typer.Typer(
    help="Benchmarks: speed and accuracy, printed as tables (or --json).", no_args_is_help=True
)
app.add_typer(bench, name="bench")

Registrar = Callable[[typer.Typer, typer.Typer], None]

# Each command module registers its commands on the app and the bench group; one line each.
REGISTRARS: tuple[Registrar, ...] = (
    plan_commands.register,
    rehearse_commands.register,
    replay_commands.register,
    serve_commands.register,
    run_commands.register,
    campaign_commands.register,
    bench_commands.register,
    train_commands.register,
    models_commands.register,
)

for _register in REGISTRARS:
    _register(app, bench)


def main(argv: Sequence[str] | None = None) -> None:
    """Run the CLI with ``argv`` (default: ``sys.argv[1:]``)."""
    app(args=list(argv) if argv is not None else None, prog_name="unfasten")
