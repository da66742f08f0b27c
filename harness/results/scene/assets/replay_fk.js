// Forward kinematics of the arm in the replay page, from the chain the harness writes into it:
// the same product of joint transforms as planner::chain::Chain::body_poses (URDF convention:
// body i = body i-1 * parent_from_joint_i * rotation about axis_i by q_i). Matrices are 4x4,
// row-major, as flat arrays of 16 numbers. Also loaded by node in harness/tests/report.rs,
// which holds it against `harness fk` to 1e-9 m.
(function (root) {
  "use strict";

  function multiply(a, b) {
    const out = new Array(16).fill(0);
    for (let r = 0; r < 4; r++) {
      for (let c = 0; c < 4; c++) {
        let s = 0;
        for (let k = 0; k < 4; k++) s += a[4 * r + k] * b[4 * k + c];
        out[4 * r + c] = s;
      }
    }
    return out;
  }

  // Rotation about the unit `axis` by `angle` (Rodrigues), or a translation along it.
  function motion(axis, value, prismatic) {
    if (prismatic) {
      return [1, 0, 0, axis[0] * value, 0, 1, 0, axis[1] * value, 0, 0, 1, axis[2] * value, 0, 0, 0, 1];
    }
    const [x, y, z] = axis;
    const s = Math.sin(value);
    const c = Math.cos(value);
    const t = 1 - c;
    return [
      t * x * x + c, t * x * y - s * z, t * x * z + s * y, 0,
      t * x * y + s * z, t * y * y + c, t * y * z - s * x, 0,
      t * x * z - s * y, t * y * z + s * x, t * z * z + c, 0,
      0, 0, 0, 1,
    ];
  }

  // Base-frame pose of every body for the joint values `q`, and of the tip.
  function bodyPoses(chain, q) {
    let pose = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
    const bodies = chain.joints.map((j, i) => {
      pose = multiply(multiply(pose, j.origin), motion(j.axis, q[i], j.prismatic));
      return pose;
    });
    return { bodies, tip: multiply(pose, chain.tip) };
  }

  // A point given in a body frame, in the base frame.
  function apply(pose, p) {
    return [0, 1, 2].map((r) => pose[4 * r] * p[0] + pose[4 * r + 1] * p[1] + pose[4 * r + 2] * p[2] + pose[4 * r + 3]);
  }

  const api = { multiply, motion, bodyPoses, apply };
  if (typeof module !== "undefined" && module.exports) module.exports = api;
  else root.ReplayFk = api;
})(typeof window !== "undefined" ? window : globalThis);
