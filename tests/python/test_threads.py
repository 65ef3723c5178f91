"""Several instances at once and one instance from several threads (libcosim does both)."""

import threading

from driver import Master
from conftest import output_names

STEPS = 4
H = 0.05


def run(version, unzipdir, radius, names, name):
    m = Master(version, unzipdir, name=name, params={"section.radius": radius})
    for _ in range(STEPS):
        m.step(H)
    out = [x.hex() for x in m.get_real(names)]
    m.free()
    return out


def test_instances_in_threads_equal_sequential_runs(unzipped, md2):
    names = output_names(md2)
    for version in (2, 3):
        radii = [8.0 + 0.25 * k for k in range(16)]
        sequential = [run(version, unzipped[version], r, names, f"s{k}") for k, r in enumerate(radii)]
        results = [None] * len(radii)

        def work(k):
            results[k] = run(version, unzipped[version], radii[k], names, f"p{k}")

        threads = [threading.Thread(target=work, args=(k,)) for k in range(len(radii))]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert results == sequential


def test_one_instance_from_different_threads_in_turn(unzipped, md2):
    names = output_names(md2)
    m = Master(2, unzipped[2], name="moved")
    for _ in range(STEPS):
        t = threading.Thread(target=m.step, args=(H,))
        t.start()
        t.join()
    moved = [x.hex() for x in m.get_real(names)]
    m.free()
    assert moved == run(2, unzipped[2], 10.0, names, "fixed")
