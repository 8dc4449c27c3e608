// Plain-words phrasing of the reason codes bisnavd sends in controlLaw.reason and mission.reason
// (server/runtime/mission_runner.cpp stopReasonName, navigation/control switchReasonName).
// Unknown codes fall back to the code with underscores turned into spaces; free text passes through.

const kReasons: Record<string, string> = {
  // stop reasons
  no_trajectory: 'no trajectory to follow',
  stale_odometry: 'odometry is out of date (vehicle link)',
  stale_scan: 'laser scans are out of date',
  arrived: 'arrived at the goal',
  invalid_state: 'vehicle state is invalid',
  operator: 'the operator pressed STOP',
  shutdown: 'the server is shutting down',
  paused: 'paused by the operator',
  // multiplexer switch reasons (paper §4.1)
  start: 'start of the trajectory',
  distance_out_of_domain: 'too far from the nominal position (outside the flat law domain)',
  heading_out_of_domain: 'heading error outside the flat law domain',
  back_in_domain: 'back in the flat law domain',
  too_far_behind: 'too far behind the schedule: nominal point frozen',
  caught_up: 'caught up with the nominal point',
  none: '',
};

export function plainReason(code: string): string {
  if (code in kReasons) return kReasons[code];
  if (/^[a-z0-9_]+$/.test(code)) return code.replace(/_/g, ' ');
  return code;
}

/** Health hints from a stop reason: which status-bar item it concerns. */
export function reasonHealth(code: string): 'laser' | 'vehicleLink' | null {
  if (code === 'stale_scan') return 'laser';
  if (code === 'stale_odometry') return 'vehicleLink';
  return null;
}
