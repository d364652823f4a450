"""The simulator (the ground truth) imports nothing from ``core/`` or ``bag/``."""
import subprocess
import sys
import textwrap


def test_simulator_imports_neither_core_nor_bag(tmp_path):
    code = textwrap.dedent(f'''
        import importlib, pkgutil, sys
        import grasp_stiffness_ros.sim as sim
        names = [m.name for m in pkgutil.iter_modules(sim.__path__) if m.name != '__main__']
        for name in names:
            importlib.import_module('grasp_stiffness_ros.sim.' + name)
        sim.simulate('two_finger_pinch', {str(tmp_path / 'pinch')!r}, seed=1, noise=False)
        bad = [m for m in sys.modules
               if m.startswith(('grasp_stiffness_ros.core', 'grasp_stiffness_ros.bag'))]
        assert not bad, bad
        print(len(names))
    ''')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert int(out.stdout.strip()) >= 12
