"""
The offline tools' command-line checks, made before any work.

A bad argument is refused by argparse, with the option and the reason, the
usage and exit status 2, before a run starts: a number that is not finite,
a seed numpy cannot take, a count of nothing, an output folder that cannot be
made.  Found any later, the same argument was a traceback after the runs,
whose results were then lost.

The number types are for ``add_argument(type=...)``; :func:`output_folder`
takes the parser, to refuse through it.
"""

import argparse
import math
import os
from pathlib import Path


def finite(text: str) -> float:
    """
    Return a finite number, or refuse the argument.

    :param text: the argument
    :returns: the number
    :raises argparse.ArgumentTypeError: for text that is no number, or not a finite one
    """
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'not a number: {text!r}') from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f'must be a finite number, got {text!r}')
    return value


def positive(text: str) -> float:
    """
    Return a finite number above 0, or refuse the argument.

    :param text: the argument
    :returns: the number
    :raises argparse.ArgumentTypeError: otherwise
    """
    value = finite(text)
    if value <= 0.0:
        raise argparse.ArgumentTypeError(f'must be above 0, got {text!r}')
    return value


def non_negative(text: str) -> float:
    """
    Return a finite number of at least 0, or refuse the argument.

    :param text: the argument
    :returns: the number
    :raises argparse.ArgumentTypeError: otherwise
    """
    value = finite(text)
    if value < 0.0:
        raise argparse.ArgumentTypeError(f'must be at least 0, got {text!r}')
    return value


def _whole_number(text, kind):
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'a {kind} is a whole number, got {text!r}') from None


def seed(text: str) -> int:
    """
    Return a random generator's seed: a whole number of at least 0, as numpy takes them.

    :param text: the argument
    :returns: the seed
    :raises argparse.ArgumentTypeError: otherwise
    """
    value = _whole_number(text, 'seed')
    if value < 0:
        raise argparse.ArgumentTypeError(f'a seed is at least 0, got {text!r}')
    return value


def count(text: str) -> int:
    """
    Return how many of a thing to make: a whole number of at least 1.

    :param text: the argument
    :returns: the count
    :raises argparse.ArgumentTypeError: otherwise
    """
    value = _whole_number(text, 'count')
    if value < 1:
        raise argparse.ArgumentTypeError(f'must be at least 1, got {text!r}')
    return value


def output_folder(parser: argparse.ArgumentParser, folder: Path,
                  option: str = '--output') -> Path:
    """
    Make the folder the results go into now, or refuse it through the parser.

    :param parser: the tool's parser, which exits with status 2 and the reason
    :param folder: the folder
    :param option: the option that named it, for the reason
    :returns: the folder, made
    """
    if folder.exists() and not folder.is_dir():
        parser.error(f'{option} {folder}: that is a file, not a folder')
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        parser.error(f'{option} {folder}: the folder cannot be made '
                     f'({error.strerror or error})')
    if not os.access(folder, os.W_OK | os.X_OK):
        parser.error(f'{option} {folder}: the folder is not writable')
    return folder
