"""``python -m bullet_sim.sensors --out DIR``: the sensor timings (see bullet_sim.sensors.benchmark.main)."""

from bullet_sim.sensors.benchmark import main

if __name__ == "__main__":
    raise SystemExit(main())
