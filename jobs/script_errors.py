"""The study scripts' bad input as one error line, not a traceback.

    import script_errors
    if __name__ == "__main__":
        script_errors.run("name", main)

A missing or unreadable file, a missing column, a malformed value end the
script with "name: error: ..." and status 1. RF_TRACEBACK=1 shows the
traceback instead (for a bug in the script itself).
"""
import os
import sys


def run(who, main):
    if os.environ.get("RF_TRACEBACK"):
        return sys.exit(main())
    try:
        status = main()
    except OSError as e:
        sys.exit("%s: error: %s" % (who, e))
    except KeyError as e:
        sys.exit("%s: error: the input has no column or entry %s (RF_TRACEBACK=1 shows where)" % (who, e))
    except (ValueError, TypeError, IndexError, ZeroDivisionError) as e:
        sys.exit("%s: error: malformed input: %s (RF_TRACEBACK=1 shows where)" % (who, e))
    sys.exit(status)
