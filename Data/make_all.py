"""Regenerates every model of Data/ and validates it with shared/data's checker when that is
present. Run: /usr/bin/python3 Data/make_all.py"""
import glob
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = ['make_layered_fault_box.py', 'make_nested_spheres.py', 'make_dangling_fault.py',
           'make_handmade.py', 'make_stress_models.py']


def main():
    for s in SCRIPTS:
        subprocess.check_call([sys.executable, os.path.join(HERE, s)], cwd=HERE)
    checker = os.path.join(HERE, '..', '..', 'shared', 'data', 'check_fragment_model.py')
    if os.path.exists(checker):
        files = sorted(glob.glob(os.path.join(HERE, '*.vtp')))
        return subprocess.call([sys.executable, checker, '--json', '--intersections'] + files)
    print('shared/data/check_fragment_model.py not found: models written, not validated')
    return 0


if __name__ == '__main__':
    sys.exit(main())
