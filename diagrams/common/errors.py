"""How hapticsim reports input it refuses.

Library code raises ValueError with a message that names what is wrong. The loaders of the files a user
writes (scenario, parameter and grid files) raise InputFileError, whose message also names the file.
Only the command line turns either into one line on stderr and exit status 2; any other exception is
a defect of hapticsim and keeps its traceback.
"""


class InputFileError(ValueError):
    """A file a user gave (scenario, parameters, calibration grid) that cannot be read or is malformed."""
