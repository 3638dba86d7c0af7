#!/usr/bin/python3
"""Measured against predicted v, omega and path of a validation run.

    plot_validation.py <validate's CSV> <out.png>

The CSV is written by `rosrun diffbot_identification validate <bag> --config <robot.yaml> --png <out.png>`
(columns t, v_measured, v_predicted, omega_measured, omega_predicted, x_measured, y_measured,
x_predicted, y_predicted, yaw_measured, yaw_predicted).
"""
import csv
import sys

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    if len(argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    with open(argv[1], newline='') as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.stderr.write('plot_validation: %s has no rows\n' % argv[1])
        return 1
    col = {k: [float(r[k]) for r in rows] for k in rows[0]}
    fig = plt.figure(figsize=(11, 7))
    ax_v = fig.add_subplot(2, 2, 1)
    ax_w = fig.add_subplot(2, 2, 3, sharex=ax_v)
    ax_p = fig.add_subplot(1, 2, 2)
    ax_v.plot(col['t'], col['v_measured'], lw=0.8, label='measured')
    ax_v.plot(col['t'], col['v_predicted'], lw=0.8, label='predicted')
    ax_v.set_ylabel('v [m/s]')
    ax_v.legend(loc='upper right')
    ax_w.plot(col['t'], col['omega_measured'], lw=0.8, label='measured')
    ax_w.plot(col['t'], col['omega_predicted'], lw=0.8, label='predicted')
    ax_w.set_ylabel('omega [rad/s]')
    ax_w.set_xlabel('t [s]')
    ax_p.plot(col['x_measured'], col['y_measured'], lw=1.0, label='measured')
    ax_p.plot(col['x_predicted'], col['y_predicted'], lw=1.0, ls='--', label='predicted')
    ax_p.set_aspect('equal', adjustable='datalim')
    ax_p.set_xlabel('x [m]')
    ax_p.set_ylabel('y [m]')
    ax_p.set_title('path (odom)')
    ax_p.legend(loc='best')
    fig.suptitle('the run replayed through the fitted model')
    fig.tight_layout()
    fig.savefig(argv[2], dpi=100)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
