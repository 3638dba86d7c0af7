# The benchmark's fixed grid (tools/bench.sh, docs/BENCHMARKS.md): the shipped robot and gains, the
# goal at the origin, starts 0.5 m around it on a 2.5 cm grid, 8 headings: 41 x 41 x 8 = 13448 runs.
goal: {x: 0.0, y: 0.0, yaw: 0.0}
x: {min: -0.5, max: 0.5, count: 41}
y: {min: -0.5, max: 0.5, count: 41}
yaw: {count: 8}
time_limit: 30.0
