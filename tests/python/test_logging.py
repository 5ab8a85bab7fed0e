"""Logging through the importer's logger: the FMU passes its text as an argument of a "%s"
format, so printf directives inside a message arrive as literal text; categories are the
declared ones; fmi2SetDebugLogging is honoured."""

from __future__ import annotations

import ftsta

# printf directives that would read missing varargs (%s, %x) or write through one (%n) if the
# FMU used the text as the format: a crash or garbage instead of this exact text.
NAME = "quad%s%n%x-100%"
CATEGORY = "no-such-category-%s%n%d-50%"


def test_percent_in_a_message_arrives_intact(unzipdir):
    found = ftsta.run_worker("percent-log", unzipdir, NAME, CATEGORY)
    records = found["records"]
    # An unknown category is refused, and the message quotes it: a text with '%' to log.
    assert found["status"] == ftsta.ERROR, ftsta.STATUS_NAMES[found["status"]]
    quoting = [r for r in records if r["message"] and CATEGORY in r["message"]]
    assert quoting, "no message quoting the category intact:\n" + "\n".join(
        str(r["message"]) for r in records)
    for r in records:
        # The instance name is a separate logger argument: it must be passed through as given.
        assert r["instance"] == NAME, r
        # Wherever the name or the category shows inside a message, it is whole.
        if r["message"] and "quad" in r["message"]:
            assert NAME in r["message"], r["message"]
        if r["message"] and "no-such-category" in r["message"]:
            assert CATEGORY in r["message"], r["message"]


def test_messages_use_declared_categories(new_instance, md):
    declared = {c.name for c in md.logCategories}
    inst = new_instance(logging_on=True)
    inst.initialize()
    unknown = max(v.valueReference for v in md.modelVariables) + 1000
    inst.set_real_status([unknown], [0.0])  # an error, always logged
    assert inst.messages
    for m in inst.messages:
        assert m.category in declared, f"category {m.category!r} not in {sorted(declared)}"


def test_debug_logging_off_keeps_only_errors(new_instance, md):
    """With logging off, a normal run logs nothing, while an error is still logged."""
    inst = new_instance(logging_on=False)
    inst.initialize()
    for i in range(10):
        inst.step({}, i * 1e-3, 1e-3)
    assert not inst.messages, inst.text()
    unknown = max(v.valueReference for v in md.modelVariables) + 1000
    assert inst.set_real_status([unknown], [0.0]) == ftsta.ERROR
    assert [m for m in inst.messages if m.status == ftsta.ERROR], "error not logged"


def test_set_debug_logging_switches_messages_on(new_instance):
    """Debug logging enabled through fmi2SetDebugLogging (all categories) makes a normal run
    talk; switched off again, it is silent."""
    inst = new_instance(logging_on=False)
    inst.slave.setDebugLogging(True, [])
    inst.initialize()
    for i in range(3):
        inst.step({}, i * 1e-3, 1e-3)
    assert inst.messages, "debug logging on, but a run logged nothing"
    assert all(m.status == ftsta.OK for m in inst.messages), inst.text()
    inst.slave.setDebugLogging(False, [])
    del inst.messages[:]
    for i in range(3, 6):
        inst.step({}, i * 1e-3, 1e-3)
    assert not inst.messages, inst.text()
