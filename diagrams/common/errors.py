"""The one exception type for mistakes a user can fix (bad files, bad flags, out-of-range input).

The command line prints such an error as a single line and exits non-zero; anything else that escapes
is a defect of hapticsim and keeps its traceback.
"""


class UserInputError(ValueError):
    """Input from a user (file, flag, value) that hapticsim refuses; the message names what is wrong."""
