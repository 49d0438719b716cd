//! The floor kernel of `../shared/bench/floor-kernel`, carried here so that every benchmark can
//! run it in the same process and report its own rate as a ratio to it. It mirrors that file's
//! step exactly: 8 slab-test rays against a small room, a disk check for the forward move, the
//! 18-bit state, a greedy choice over five actions, and a dense Q update of 19 rows.

use std::hint::black_box;
use std::time::Instant;

const ACTIONS: usize = 5;
const RADIUS: f32 = 6.0;
const STEP: f32 = 6.0;
const NEAR: f32 = 18.0;
const FAR: f32 = 30.0;

#[derive(Clone, Copy)]
struct Aabb {
    min_x: f32,
    min_y: f32,
    max_x: f32,
    max_y: f32,
}

// The kernel's own comparisons (not `f32::min`/`max`, whose NaN handling costs more), so that
// the baseline is exactly as fast as the shared kernel.
fn lo(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

fn hi(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

fn ray(boxes: &[Aabb], ox: f32, oy: f32, dx: f32, dy: f32) -> f32 {
    let (ix, iy) = (1.0 / dx, 1.0 / dy);
    let mut best = FAR;
    for b in boxes {
        let (tx1, tx2) = ((b.min_x - ox) * ix, (b.max_x - ox) * ix);
        let (ty1, ty2) = ((b.min_y - oy) * iy, (b.max_y - oy) * iy);
        let t_in = hi(hi(lo(tx1, tx2), lo(ty1, ty2)), 0.0);
        let t_out = lo(hi(tx1, tx2), hi(ty1, ty2));
        let t = if t_in <= t_out { t_in } else { f32::INFINITY };
        best = lo(best, t);
    }
    best
}

fn disk_hits(boxes: &[Aabb], x: f32, y: f32) -> bool {
    boxes.iter().any(|b| {
        let (cx, cy) = (x.clamp(b.min_x, b.max_x), y.clamp(b.min_y, b.max_y));
        (x - cx) * (x - cx) + (y - cy) * (y - cy) < RADIUS * RADIUS
    })
}

/// Runs `steps` kernel steps and returns steps per second.
pub fn floor_kernel_rate(steps: usize) -> f64 {
    let (w, h) = (240.0f32, 180.0f32);
    let mut boxes = vec![
        Aabb { min_x: -10.0, min_y: -10.0, max_x: 0.0, max_y: h + 10.0 },
        Aabb { min_x: w, min_y: -10.0, max_x: w + 10.0, max_y: h + 10.0 },
        Aabb { min_x: -10.0, min_y: -10.0, max_x: w + 10.0, max_y: 0.0 },
        Aabb { min_x: -10.0, min_y: h, max_x: w + 10.0, max_y: h + 10.0 },
    ];
    for (x, y) in [(60.0, 40.0), (150.0, 50.0), (100.0, 120.0), (190.0, 140.0), (40.0, 140.0), (200.0, 80.0)] {
        boxes.push(Aabb { min_x: x, min_y: y, max_x: x + 12.0, max_y: y + 12.0 });
    }
    let mounts = [-112f32, -68.0, -45.0, -22.0, 22.0, 45.0, 68.0, 112.0];
    let facings = [-90f32, -90.0, 0.0, 0.0, 0.0, 0.0, 90.0, 90.0];
    let turns = [0.0f32, 22.5, -22.5, 45.0, -45.0];
    let mut q = vec![[0f32; ACTIONS]; 1 << 18];
    let mut rng = 0x9e3779b97f4a7c15u64;
    let mut next_random = move || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        rng
    };
    let (mut x, mut y, mut heading) = (120.0f32, 90.0f32, 0.0f32);
    let mut state = 0u32;
    let started = Instant::now();
    for _ in 0..steps {
        let row = q[state as usize];
        let mut action = 0;
        for a in 1..ACTIONS {
            if row[a] > row[action] {
                action = a;
            }
        }
        if ((next_random() >> 40) as f32 / (1u64 << 24) as f32) < 0.1 {
            action = (next_random() % ACTIONS as u64) as usize;
        }
        let mut stuck = false;
        if action == 0 {
            let (nx, ny) = (x + STEP * heading.cos(), y + STEP * heading.sin());
            if disk_hits(&boxes, nx, ny) {
                stuck = true
            } else {
                x = nx;
                y = ny;
            }
        } else {
            heading += turns[action].to_radians();
        }
        let mut next = 0u32;
        for s in 0..8 {
            let m = heading + mounts[s].to_radians();
            let f = heading + facings[s].to_radians();
            let d = ray(&boxes, x + RADIUS * m.cos(), y + RADIUS * m.sin(), f.cos(), f.sin());
            if d < NEAR {
                next |= 1 << (2 * s)
            } else if d < FAR {
                next |= 1 << (2 * s + 1)
            }
        }
        if ray(&boxes, x, y, heading.cos(), heading.sin()) < RADIUS + 4.0 {
            next |= 1 << 16
        }
        if stuck {
            next |= 1 << 17
        }
        let reward = if stuck {
            -3.0
        } else if action == 0 {
            1.0
        } else {
            0.0
        };
        let best_next = q[next as usize].iter().cloned().fold(f32::MIN, f32::max);
        let target = reward + 0.9 * best_next;
        for bit in 0..19 {
            let s = if bit == 18 { state } else { state ^ (1 << bit) } as usize;
            let v = &mut q[s][action];
            *v += 0.5 * (target - *v);
        }
        state = next;
    }
    let seconds = started.elapsed().as_secs_f64();
    black_box(&q);
    steps as f64 / seconds
}
