# Three gain sets on the default map's grid (docs/SWEEP.md compares them): the shipped gains, a set
# half as fast, and one twice as fast. 3 x 25 x 25 x 8 = 15000 runs.
goal: {x: 0.0, y: 0.0, yaw: 0.0}
x: {min: -0.3, max: 0.3, count: 25}
y: {min: -0.3, max: 0.3, count: 25}
yaw: {count: 8}
time_limit: 30.0
gains:
  - {name: shipped, K1: 2.0, K2: 6.0, K3: 2.0}
  - {name: half, K1: 1.0, K2: 3.0, K3: 2.0}
  - {name: double, K1: 4.0, K2: 12.0, K3: 2.0}
