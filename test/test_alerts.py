"""Alert set with clearing hysteresis, levels and the message format of DESIGN.md section 5."""
from grasp_stiffness_ros.core.alerts import alert_level, alert_message, AlertTracker
from grasp_stiffness_ros.core.conventions import Level


def test_raise_is_immediate_clear_needs_consecutive_releases():
    t = AlertTracker(['f1', 'f2'], clear_samples=3)
    key = ('slip_risk', 'f1')
    assert t.step([key], []) is True
    assert t.active == (key,)
    # Neither raised nor released (inside the hysteresis band): holds, and resets the count.
    assert t.step([], [key]) is False
    assert t.step([], []) is False
    assert t.step([], [key]) is False
    assert t.step([], [key]) is False
    assert t.active == (key,)
    assert t.step([], [key]) is True  # third consecutive release
    assert t.active == ()


def test_canonical_order_and_message():
    t = AlertTracker(['f1', 'f2', 'f3'], clear_samples=1)
    t.step([('hertz_validity', 'f3'), ('stale', 'f2'), ('hertz_validity', 'f1'),
            ('unstable', '')], [])
    assert t.active == (('unstable', ''), ('stale', 'f2'), ('hertz_validity', 'f1'),
                        ('hertz_validity', 'f3'))
    assert alert_message(t.active) == 'unstable; stale: f2; hertz_validity: f1, f3'
    assert alert_level(t.active) == Level.STALE
    assert alert_level(()) == Level.OK
    assert alert_level([('unstable', ''), ('contact_lost', 'f1')]) == Level.ERROR
