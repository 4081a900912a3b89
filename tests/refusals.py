"""One row of the table of refused inputs (README, Reliability)."""
from collections import namedtuple

#: category (e.g. "CLI options"), what is given (one line), a zero-argument callable
#: that must raise, the exception type, and a regular expression its message matches
Refusal = namedtuple("Refusal", "category what call error match")
