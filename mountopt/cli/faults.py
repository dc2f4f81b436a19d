"""One exit code per fault, the same in every command (DESIGN §5: 2 bad input, 1 other).

A fault of the model (a bad file, an under-supported machine, values the methods refuse) is
exit 2 with the library's message; a numerical failure whose cause is not known (numpy's or
LAPACK's own text) is exit 1 and says what it most likely means. No physics here.
"""

from __future__ import annotations

EXIT_FAILURE = 1
EXIT_BAD_INPUT = 2

__all__ = ["EXIT_BAD_INPUT", "EXIT_FAILURE", "failure"]


def failure(err: BaseException, file: object, action: str) -> tuple[str, int]:
    """The ``error:`` text and exit code of an exception out of the library.

    Parameters
    ----------
    err : BaseException
        What was raised.
    file : object
        The problem file, named at the start of the message.
    action : str
        What failed, e.g. ``"analysis"``.
    """
    import numpy as np

    from ..model import InputError
    from ..model.errors import numerical_failure_message

    if isinstance(err, InputError):
        return str(err), EXIT_BAD_INPUT
    if isinstance(err, np.linalg.LinAlgError):
        return f"{file}: {action} failed: {numerical_failure_message(err)}", EXIT_FAILURE
    if isinstance(err, (ValueError, NotImplementedError)):
        return f"{file}: {err}", EXIT_BAD_INPUT
    return f"{file}: {action} failed: {err}", EXIT_FAILURE
