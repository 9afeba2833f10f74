"""What every Python test suite here shares: @test runs a test and prints
"ok   NAME" or "FAIL NAME (line N: code): why"; done(name) prints the last
line, "NAME: N passed, M failed", and exits 1 if any failed."""
import sys
import traceback

results = {"pass": 0, "fail": 0}


def test(fn):
    try:
        fn()
        results["pass"] += 1
        print("ok   " + fn.__name__)
    except Exception as e:  # noqa: BLE001 - a test report, not error handling
        results["fail"] += 1
        where = traceback.extract_tb(e.__traceback__)[-1]
        print("FAIL %s (line %d: %s): %r" % (fn.__name__, where.lineno, where.line, getattr(e, "msg", None) or e))
    sys.stdout.flush()
    return fn


def failed(why):
    results["fail"] += 1
    print("FAIL " + why)


def done(name, extra=""):
    print("%s: %d passed, %d failed%s" % (name, results["pass"], results["fail"], extra))
    sys.exit(1 if results["fail"] else 0)
