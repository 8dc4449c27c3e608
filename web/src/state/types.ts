// Domain types of the UI model. Units: metres, radians, seconds, m/s; world frame = map frame
// (x right/east, y up/north, theta counter-clockwise from +x). Vehicle pose is the REAR-axle
// mid-point R (navigation/core/vehicle_state.hpp); speed v is the signed speed of the FRONT-axle
// mid-point F. Positive steering turns left.

export type Role = 'viewer' | 'operator' | 'admin';

/** Multiplexer mode of the control-law selector (paper §4.1, Fig. 10). */
export type ControlMode = 'flat' | 'ttb' | 'frozen' | 'manual' | 'stop' | 'none';

export interface Pose {
  x: number;
  y: number;
  theta: number;
}

export interface Point {
  x: number;
  y: number;
}

export interface Pedestrian {
  id: string;
  x: number;
  y: number;
  vx: number;
  vy: number;
}

export interface LaserScanView {
  /** End points of valid beams in the world frame. */
  points: Point[];
  /** Laser origin in the world frame. */
  origin: Point;
}

export interface Distribution {
  /** Row-major probabilities, rows = speed bins (index 0 = lowest speed), cols = steering bins. */
  values: number[];
  rows: number;
  cols: number;
  vMin: number;
  vMax: number;
  phiMin: number;
  phiMax: number;
}

export type HealthLevel = 'ok' | 'warn' | 'fault' | 'unknown';

export interface Health {
  laser: HealthLevel;
  vehicleLink: HealthLevel;
  localisation: HealthLevel;
  localisationScore: number | null;
}

export interface Telemetry {
  /** Server time of the tick, seconds. */
  t: number;
  pose: Pose;
  /** Signed speed of F, m/s. */
  v: number;
  steerFront: number;
  steerRear: number;
  /** Last command sent to the vehicle port (after avoidance and the limiter): the applied (V, Phi). */
  cmdV: number;
  cmdPhi: number;
  mode: ControlMode;
  modeReason: string;
  /** Planned (nominal) commands at this tick, if executing. */
  plannedV: number | null;
  plannedPhi: number | null;
  nominal: Pose | null;
  scan: LaserScanView | null;
  pedestrians: Pedestrian[];
  distribution: Distribution | null;
  health: Health;
  missionState: string;
  driving: boolean;
  paused: boolean;
  eStop: boolean;
  stopReason: string | null;
  mapping: MappingProgress | null;
}

export interface MappingProgress {
  landmarks: number;
  areaM2: number;
  quality: number | null;
}

export interface PathProposal {
  pathId: string;
  points: Pose[];
  /** Signed speed of F at each point, m/s (same length as points). */
  speeds: number[];
  /** Indices into points where the direction of motion reverses. */
  cuspIndices: number[];
  lengthM: number;
  durationS: number;
  cusps: number;
}

export interface MapRaster {
  id: string;
  width: number;
  height: number;
  /** Metres per cell. */
  resolution: number;
  /** World position of the lower-left corner of cell (0,0). */
  originX: number;
  originY: number;
  /** Row-major, row 0 = lowest y; 0 = free, 100 = occupied, -1 = unknown. */
  cells: Int8Array | number[];
}

export interface Landmark {
  id: string;
  x: number;
  y: number;
}

export interface MapInfo {
  id: string;
  name: string;
  active: boolean;
}

export interface Factsheet {
  wheelbase: number;
  track: number;
  length: number;
  width: number;
  /** Distance from the rear axle R back to the rear bumper. */
  rearOverhang: number;
  wheelRadius: number;
  vMax: number;
  phiMax: number;
}

export type ConnectionStatus = 'connecting' | 'open' | 'closed';

export interface ModeSample {
  t: number;
  mode: ControlMode;
}

export interface SeriesSample {
  t: number;
  planned: number | null;
  applied: number;
}

export interface UiEvent {
  t: number;
  kind: 'replan' | 'mode' | 'arrived' | 'stopped' | 'info' | 'error';
  text: string;
}
