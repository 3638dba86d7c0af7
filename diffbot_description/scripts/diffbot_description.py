#!/usr/bin/python3
"""Prints the robot description (urdf/diffbot.urdf) for the simulator's ~base_frame, as roslaunch's
<param command=...> takes it:

    diffbot_description.py [--base-frame NAME] [--urdf FILE]

With the default base_link the URDF is printed as it is (base_link, the root, is the frame the
simulator's odometry and TF move). With another name, base_footprint say (REP 120, TurtleBot3's
and gazebo_ros_diff_drive's choice), a root link of that name is added, joined to base_link by a
fixed joint with the identity transform (base_link already lies on the ground under the axle
midpoint, where REP 120 puts base_footprint), so odom -> base_footprint (the simulator) ->
base_link -> wheels (robot_state_publisher) is one tree.
"""
import argparse
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

DEFAULT_URDF = Path(__file__).resolve().parent.parent / 'urdf' / 'diffbot.urdf'
BASE_LINK = 'base_link'


def description(urdf_text, base_frame):
    """The URDF text with `base_frame` as its root link."""
    if base_frame == BASE_LINK:
        return urdf_text
    robot = ET.fromstring(urdf_text)
    if robot.find(f"link[@name='{base_frame}']") is not None:
        raise ValueError(f'the URDF already has a link named {base_frame}')
    root_link = ET.Element('link', name=base_frame)
    joint = ET.Element('joint', name=f'{base_frame}_joint', type='fixed')
    ET.SubElement(joint, 'parent', link=base_frame)
    ET.SubElement(joint, 'child', link=BASE_LINK)
    ET.SubElement(joint, 'origin', xyz='0 0 0', rpy='0 0 0')
    robot.insert(0, joint)
    robot.insert(0, root_link)
    return ET.tostring(robot, encoding='unicode') + '\n'


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--base-frame', default=BASE_LINK, help='the simulator\'s ~base_frame (default base_link)')
    parser.add_argument('--urdf', default=str(DEFAULT_URDF), help='the URDF file (default urdf/diffbot.urdf)')
    args = parser.parse_args(argv)
    base_frame = args.base_frame.lstrip('/')
    if not base_frame:
        print('diffbot_description.py: --base-frame is empty', file=sys.stderr)
        return 2
    try:
        sys.stdout.write(description(Path(args.urdf).read_text(), base_frame))
    except (OSError, ValueError, ET.ParseError) as err:
        print(f'diffbot_description.py: {err}', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
