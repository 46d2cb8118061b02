"""``agas schema DOCUMENT``: the JSON Schema of an input document, for editors and validators."""
from __future__ import annotations

import argparse
import importlib
import sys

from ..cli import EXIT_OK, CliError

#: Document -> (module, pydantic model) of its schema. The aircraft file's model belongs to
#: sas_optimizer and is imported only when asked for.
DOCUMENTS = {
    'scenario': ('agas_guidance.schemas', 'ScenarioFile'),
    'montecarlo': ('agas_guidance.schemas', 'MonteCarloFile'),
    'wind': ('agas_sim.core.wind', 'WindProfileFile'),
    'aircraft': ('sas_optimizer.schemas', 'AircraftFile'),
}


def add_parser(sub) -> None:
    p = sub.add_parser('schema', help='print the JSON Schema of an input file',
                       description='Print the JSON Schema (draft 2020-12) of a scenario, Monte '
                                   'Carlo config, wind profile or aircraft file: the model the '
                                   'loaders validate with. The committed copies are in '
                                   'docs/schemas/; files that start with a '
                                   '"# yaml-language-server: $schema=..." comment are checked '
                                   'by an editor as they are typed.')
    p.add_argument('document', choices=DOCUMENTS, help='which document')
    p.set_defaults(func=run)


def model_of(document: str):
    """The pydantic model of ``document``; CliError if its package is not installed."""
    module, name = DOCUMENTS[document]
    try:
        return getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError):
        raise CliError(f'schema {document!r} is not available here ({module}.{name} cannot '
                       'be imported)') from None


def run(args: argparse.Namespace) -> int:
    from agas_sim.core.schema_tools import json_schema_text
    sys.stdout.write(json_schema_text(model_of(args.document)))
    return EXIT_OK
