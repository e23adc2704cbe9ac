//! A small software rasterizer: one match state to an RGB frame.
//!
//! No fonts, no GPU, no dependencies: the field, both teams (with a heading
//! tick and a number per player), the ball, the score and the clock are drawn
//! with anti-aliased circles and capsules and a built-in 3 x 5 bitmap font.
//! It is fast enough (well under a millisecond at 640 x 440) not to dominate a
//! rollout that renders every cycle.

use thiserror::Error;

use crate::config::MatchConfig;
use crate::game::MatchState;
use crate::geometry::unit_from_degrees;

/// Default frame size: the field with its margin fits 640 x 440 almost exactly.
pub const DEFAULT_WIDTH: usize = 640;
pub const DEFAULT_HEIGHT: usize = 440;
/// Smallest and largest frame side the renderer accepts.
pub const MIN_SIDE: usize = 16;
pub const MAX_SIDE: usize = 8192;

/// RGB colours of the frame.
pub type Rgb = [u8; 3];
pub const HOME_COLOR: Rgb = [220, 50, 47];
pub const AWAY_COLOR: Rgb = [38, 110, 220];
const SURROUND: Rgb = [38, 104, 44];
const GRASS_A: Rgb = [58, 142, 62];
const GRASS_B: Rgb = [64, 152, 68];
const LINE: Rgb = [238, 238, 238];
const NET: Rgb = [205, 205, 205];
const TICK: Rgb = [18, 18, 18];
const BALL: Rgb = [255, 255, 255];
const BALL_EDGE: Rgb = [20, 20, 20];
const TEXT: Rgb = [250, 250, 250];
const PANEL: Rgb = [16, 40, 18];

/// Why a frame could not be drawn.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum RenderError {
    #[error("frame size {width} x {height} is not allowed: each side must be in {MIN_SIDE}..={MAX_SIDE} pixels")]
    BadSize { width: usize, height: usize },
    #[error("output buffer has {got} bytes, expected {expected} (height x width x 3, RGB)")]
    WrongBuffer { got: usize, expected: usize },
    #[error("state has {got} players, the config has {expected} (2 x players_per_team)")]
    WrongPlayers { got: usize, expected: usize },
}

/// Draws `state` into `out` (row-major, height x width x 3, RGB, top row first).
///
/// World +y (counter-clockwise, the left of a player facing +x) is up in the
/// frame; home attacks to the right.
pub fn render_rgb(
    config: &MatchConfig,
    state: &MatchState,
    width: usize,
    height: usize,
    out: &mut [u8],
) -> Result<(), RenderError> {
    check_size(width, height)?;
    if out.len() != width * height * 3 {
        return Err(RenderError::WrongBuffer {
            got: out.len(),
            expected: width * height * 3,
        });
    }
    if state.players.len() != config.num_players() {
        return Err(RenderError::WrongPlayers {
            got: state.players.len(),
            expected: config.num_players(),
        });
    }
    let mut canvas = Canvas {
        width,
        height,
        buf: out,
    };
    let view = View::fit(config, width, height);
    draw_field(&mut canvas, config, &view);
    draw_players(&mut canvas, config, state, &view);
    draw_ball(&mut canvas, config, state, &view);
    draw_hud(&mut canvas, config, state, &view);
    Ok(())
}

/// [`render_rgb`] into a new buffer.
pub fn render_rgb_vec(
    config: &MatchConfig,
    state: &MatchState,
    width: usize,
    height: usize,
) -> Result<Vec<u8>, RenderError> {
    check_size(width, height)?;
    let mut out = vec![0u8; width * height * 3];
    render_rgb(config, state, width, height, &mut out)?;
    Ok(out)
}

fn check_size(width: usize, height: usize) -> Result<(), RenderError> {
    let ok = |s: usize| (MIN_SIDE..=MAX_SIDE).contains(&s);
    if ok(width) && ok(height) {
        Ok(())
    } else {
        Err(RenderError::BadSize { width, height })
    }
}

/// World (metres, +y up) to pixels (+y down).
struct View {
    scale: f32,
    cx: f32,
    cy: f32,
}

impl View {
    fn fit(config: &MatchConfig, width: usize, height: usize) -> Self {
        let f = &config.field;
        let world_w = f.length + 2.0 * f.player_margin;
        let world_h = f.width + 2.0 * f.player_margin;
        let scale = (width as f32 / world_w).min(height as f32 / world_h);
        let scale = if scale.is_finite() && scale > 0.0 {
            scale
        } else {
            1.0
        };
        Self {
            scale,
            cx: width as f32 * 0.5,
            cy: height as f32 * 0.5,
        }
    }
    #[inline]
    fn px(&self, x: f32, y: f32) -> (f32, f32) {
        (self.cx + x * self.scale, self.cy - y * self.scale)
    }
}

/// The frame being drawn. Pixel (i, j) covers [i, i+1) x [j, j+1); its centre is (i+0.5, j+0.5).
struct Canvas<'a> {
    width: usize,
    height: usize,
    buf: &'a mut [u8],
}

impl Canvas<'_> {
    #[inline]
    fn blend(&mut self, x: usize, y: usize, c: Rgb, alpha: f32) {
        let i = (y * self.width + x) * 3;
        let px = &mut self.buf[i..i + 3];
        if alpha >= 1.0 {
            px.copy_from_slice(&c);
        } else {
            for (p, &q) in px.iter_mut().zip(c.iter()) {
                *p = (*p as f32 + (q as f32 - *p as f32) * alpha + 0.5) as u8;
            }
        }
    }

    /// Pixel index range covering [lo, hi) along an axis of `n` pixels, clipped.
    #[inline]
    fn span(lo: f32, hi: f32, n: usize) -> std::ops::Range<usize> {
        let a = lo.floor().max(0.0);
        let b = hi.ceil().min(n as f32);
        if !matches!(a.partial_cmp(&b), Some(std::cmp::Ordering::Less)) {
            return 0..0;
        }
        a as usize..b as usize
    }

    fn fill_rect(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, c: Rgb) {
        let ys = Self::span(y0.round(), y1.round(), self.height);
        let xs = Self::span(x0.round(), x1.round(), self.width);
        if xs.is_empty() {
            return;
        }
        for y in ys {
            let row = &mut self.buf[(y * self.width + xs.start) * 3..(y * self.width + xs.end) * 3];
            for px in row.chunks_exact_mut(3) {
                px.copy_from_slice(&c);
            }
        }
    }

    /// Blends a translucent rectangle (for the score panel).
    fn shade_rect(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, c: Rgb, alpha: f32) {
        for y in Self::span(y0.round(), y1.round(), self.height) {
            for x in Self::span(x0.round(), x1.round(), self.width) {
                self.blend(x, y, c, alpha);
            }
        }
    }

    /// An anti-aliased filled disc.
    fn disc(&mut self, cx: f32, cy: f32, r: f32, c: Rgb) {
        let pad = r + 1.0;
        for y in Self::span(cy - pad, cy + pad, self.height) {
            let dy = y as f32 + 0.5 - cy;
            for x in Self::span(cx - pad, cx + pad, self.width) {
                let dx = x as f32 + 0.5 - cx;
                let d = (dx * dx + dy * dy).sqrt();
                let a = (r + 0.5 - d).clamp(0.0, 1.0);
                if a > 0.0 {
                    self.blend(x, y, c, a);
                }
            }
        }
    }

    /// An anti-aliased circle outline of stroke width `w`.
    fn ring(&mut self, cx: f32, cy: f32, r: f32, w: f32, c: Rgb) {
        let pad = r + w + 1.0;
        let half = w * 0.5;
        for y in Self::span(cy - pad, cy + pad, self.height) {
            let dy = y as f32 + 0.5 - cy;
            for x in Self::span(cx - pad, cx + pad, self.width) {
                let dx = x as f32 + 0.5 - cx;
                let d = ((dx * dx + dy * dy).sqrt() - r).abs();
                let a = (half + 0.5 - d).clamp(0.0, 1.0);
                if a > 0.0 {
                    self.blend(x, y, c, a);
                }
            }
        }
    }

    /// An anti-aliased line of width `w` with round caps.
    fn line(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, w: f32, c: Rgb) {
        let half = w * 0.5;
        let pad = half + 1.0;
        let (ex, ey) = (x1 - x0, y1 - y0);
        let len2 = ex * ex + ey * ey;
        for y in Self::span(y0.min(y1) - pad, y0.max(y1) + pad, self.height) {
            let py = y as f32 + 0.5;
            for x in Self::span(x0.min(x1) - pad, x0.max(x1) + pad, self.width) {
                let px = x as f32 + 0.5;
                let t = if len2 > 0.0 {
                    (((px - x0) * ex + (py - y0) * ey) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (dx, dy) = (px - (x0 + t * ex), py - (y0 + t * ey));
                let d = (dx * dx + dy * dy).sqrt();
                let a = (half + 0.5 - d).clamp(0.0, 1.0);
                if a > 0.0 {
                    self.blend(x, y, c, a);
                }
            }
        }
    }

    /// Text in the 3 x 5 font, `s` pixels per font pixel, top-left at (x, y).
    fn text(&mut self, x: f32, y: f32, s: usize, text: &str, c: Rgb) {
        let (x0, y0) = (x.round() as i64, y.round() as i64);
        for (k, ch) in text.chars().enumerate() {
            let rows = glyph(ch);
            let gx = x0 + (k * 4 * s) as i64;
            for (r, bits) in rows.iter().enumerate() {
                for col in 0..3 {
                    if bits & (0b100 >> col) == 0 {
                        continue;
                    }
                    for dy in 0..s {
                        for dx in 0..s {
                            let px = gx + (col * s + dx) as i64;
                            let py = y0 + (r * s + dy) as i64;
                            if px >= 0
                                && py >= 0
                                && (px as usize) < self.width
                                && (py as usize) < self.height
                            {
                                self.blend(px as usize, py as usize, c, 1.0);
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Width in pixels of `text` drawn at scale `s` (3 pixels a glyph, 1 between glyphs).
pub fn text_width(text: &str, s: usize) -> usize {
    let n = text.chars().count();
    if n == 0 {
        0
    } else {
        (n * 4 - 1) * s
    }
}

/// 3 x 5 glyphs: five rows of three bits, the most significant bit leftmost.
/// Digits, capital letters (lower case is drawn as upper case) and `: - . / + '`.
fn glyph(ch: char) -> [u8; 5] {
    match ch.to_ascii_uppercase() {
        '0' => [0b111, 0b101, 0b101, 0b101, 0b111],
        '1' => [0b010, 0b110, 0b010, 0b010, 0b111],
        '2' => [0b111, 0b001, 0b111, 0b100, 0b111],
        '3' => [0b111, 0b001, 0b111, 0b001, 0b111],
        '4' => [0b101, 0b101, 0b111, 0b001, 0b001],
        '5' => [0b111, 0b100, 0b111, 0b001, 0b111],
        '6' => [0b111, 0b100, 0b111, 0b101, 0b111],
        '7' => [0b111, 0b001, 0b001, 0b010, 0b010],
        '8' => [0b111, 0b101, 0b111, 0b101, 0b111],
        '9' => [0b111, 0b101, 0b111, 0b001, 0b111],
        'A' => [0b010, 0b101, 0b111, 0b101, 0b101],
        'B' => [0b110, 0b101, 0b110, 0b101, 0b110],
        'C' => [0b011, 0b100, 0b100, 0b100, 0b011],
        'D' => [0b110, 0b101, 0b101, 0b101, 0b110],
        'E' => [0b111, 0b100, 0b110, 0b100, 0b111],
        'F' => [0b111, 0b100, 0b110, 0b100, 0b100],
        'G' => [0b011, 0b100, 0b101, 0b101, 0b011],
        'H' => [0b101, 0b101, 0b111, 0b101, 0b101],
        'I' => [0b111, 0b010, 0b010, 0b010, 0b111],
        'J' => [0b001, 0b001, 0b001, 0b101, 0b010],
        'K' => [0b101, 0b101, 0b110, 0b101, 0b101],
        'L' => [0b100, 0b100, 0b100, 0b100, 0b111],
        'M' => [0b101, 0b111, 0b111, 0b101, 0b101],
        'N' => [0b110, 0b101, 0b101, 0b101, 0b101],
        'O' => [0b010, 0b101, 0b101, 0b101, 0b010],
        'P' => [0b110, 0b101, 0b110, 0b100, 0b100],
        'Q' => [0b010, 0b101, 0b101, 0b110, 0b011],
        'R' => [0b110, 0b101, 0b110, 0b101, 0b101],
        'S' => [0b011, 0b100, 0b010, 0b001, 0b110],
        'T' => [0b111, 0b010, 0b010, 0b010, 0b010],
        'U' => [0b101, 0b101, 0b101, 0b101, 0b111],
        'V' => [0b101, 0b101, 0b101, 0b101, 0b010],
        'W' => [0b101, 0b101, 0b111, 0b111, 0b101],
        'X' => [0b101, 0b101, 0b010, 0b101, 0b101],
        'Y' => [0b101, 0b101, 0b010, 0b010, 0b010],
        'Z' => [0b111, 0b001, 0b010, 0b100, 0b111],
        ':' => [0b000, 0b010, 0b000, 0b010, 0b000],
        '-' => [0b000, 0b000, 0b111, 0b000, 0b000],
        '+' => [0b000, 0b010, 0b111, 0b010, 0b000],
        '.' => [0b000, 0b000, 0b000, 0b000, 0b010],
        '/' => [0b001, 0b001, 0b010, 0b100, 0b100],
        '\'' => [0b010, 0b010, 0b000, 0b000, 0b000],
        _ => [0; 5],
    }
}

/// Standard pitch markings (metres), shrunk to fit smaller fields.
const CENTRE_CIRCLE: f32 = 9.15;
const PENALTY_DEPTH: f32 = 16.5;
const PENALTY_HALF_WIDTH: f32 = 20.16;
const GOAL_AREA_DEPTH: f32 = 5.5;
const GOAL_AREA_HALF_WIDTH: f32 = 9.16;
const GOAL_DEPTH: f32 = 2.0;

fn draw_field(c: &mut Canvas, config: &MatchConfig, v: &View) {
    let f = &config.field;
    let (hl, hw) = (f.half_length(), f.half_width());
    // Surround, then mown stripes across the field (one stripe row, copied down).
    c.fill_rect(0.0, 0.0, c.width as f32, c.height as f32, SURROUND);
    let (left, top) = v.px(-hl, hw);
    let (right, bottom) = v.px(hl, -hw);
    let stripes = 14.0;
    let stripe_w = (right - left) / stripes;
    let xs = Canvas::span(left.round(), right.round(), c.width);
    let ys = Canvas::span(top.round(), bottom.round(), c.height);
    if let (Some(y_first), false) = (ys.clone().next(), xs.is_empty()) {
        let row_start = y_first * c.width * 3;
        for x in xs.clone() {
            let k = ((x as f32 + 0.5 - left) / stripe_w).floor() as i64;
            let color = if k.rem_euclid(2) == 0 {
                GRASS_A
            } else {
                GRASS_B
            };
            c.buf[row_start + x * 3..row_start + x * 3 + 3].copy_from_slice(&color);
        }
        let (a, b) = (row_start + xs.start * 3, row_start + xs.end * 3);
        for y in ys.skip(1) {
            let dst = y * c.width * 3;
            c.buf.copy_within(a..b, dst + xs.start * 3);
        }
    }

    let lw = (0.12 * v.scale).clamp(1.0, 3.0);
    let seg = |c: &mut Canvas, x0: f32, y0: f32, x1: f32, y1: f32, w: f32, col: Rgb| {
        let (a, b) = v.px(x0, y0);
        let (p, q) = v.px(x1, y1);
        c.line(a, b, p, q, w, col);
    };
    let rect = |c: &mut Canvas, x0: f32, y0: f32, x1: f32, y1: f32, w: f32, col: Rgb| {
        seg(c, x0, y0, x1, y0, w, col);
        seg(c, x1, y0, x1, y1, w, col);
        seg(c, x1, y1, x0, y1, w, col);
        seg(c, x0, y1, x0, y0, w, col);
    };

    // Goals behind the goal lines: a light net and white posts.
    let gh = f.goal_half_width;
    for side in [-1.0f32, 1.0] {
        let (gx0, gy0) = v.px(side * hl, gh);
        let (gx1, gy1) = v.px(side * (hl + GOAL_DEPTH), -gh);
        let (x0, x1) = (gx0.min(gx1), gx0.max(gx1));
        c.shade_rect(x0, gy0, x1, gy1, NET, 0.55);
        rect(c, side * hl, gh, side * (hl + GOAL_DEPTH), -gh, lw, LINE);
    }

    // Touch and goal lines, halfway line, centre circle and spot.
    rect(c, -hl, hw, hl, -hw, lw, LINE);
    seg(c, 0.0, hw, 0.0, -hw, lw, LINE);
    let (ox, oy) = v.px(0.0, 0.0);
    let circle = CENTRE_CIRCLE.min(hw * 0.5).min(hl * 0.5);
    c.ring(ox, oy, circle * v.scale, lw, LINE);
    c.disc(ox, oy, lw.max(1.5), LINE);

    // Penalty and goal areas.
    let pd = PENALTY_DEPTH.min(hl * 0.4);
    let pw = PENALTY_HALF_WIDTH.min(hw * 0.9);
    let ad = GOAL_AREA_DEPTH.min(hl * 0.15);
    let aw = GOAL_AREA_HALF_WIDTH.min(hw * 0.5).max(gh.min(hw));
    for side in [-1.0f32, 1.0] {
        rect(c, side * hl, pw, side * (hl - pd), -pw, lw, LINE);
        rect(c, side * hl, aw, side * (hl - ad), -aw, lw, LINE);
        let (sx, sy) = v.px(side * (hl - pd * 11.0 / 16.5), 0.0);
        c.disc(sx, sy, lw.max(1.5), LINE);
    }
}

/// Radius of a drawn player in pixels: larger than life, so it stays visible.
fn player_radius(v: &View) -> f32 {
    (1.3 * v.scale).max(3.0)
}

fn draw_players(c: &mut Canvas, config: &MatchConfig, state: &MatchState, v: &View) {
    let n = config.players_per_team;
    let r = player_radius(v);
    let numbers = r >= 5.0;
    let edge = (r * 0.18).max(1.0);
    for (i, body) in state.players.iter().enumerate() {
        let team_color = if i < n { HOME_COLOR } else { AWAY_COLOR };
        let (x, y) = v.px(body.pos.x, body.pos.y);
        if !(x.is_finite() && y.is_finite()) {
            continue;
        }
        let dir = if body.dir.is_finite() { body.dir } else { 0.0 };
        let u = unit_from_degrees(dir);
        // Heading tick from the centre out past the edge (+y up in the world, down in pixels).
        let reach = r + (0.45 * r).max(3.0);
        c.line(
            x,
            y,
            x + u.x * reach,
            y - u.y * reach,
            (r * 0.38).max(1.5),
            TICK,
        );
        c.disc(x, y, r, TICK);
        c.disc(x, y, r - edge, team_color);
        if numbers {
            let label = (i % n + 1).to_string();
            let s = if r >= 11.0 { 2 } else { 1 };
            let w = text_width(&label, s) as f32;
            c.text(x - w * 0.5, y - 2.5 * s as f32, s, &label, TEXT);
        }
    }
}

fn draw_ball(c: &mut Canvas, config: &MatchConfig, state: &MatchState, v: &View) {
    let b = state.ball.pos;
    let (x, y) = v.px(b.x, b.y);
    if !(x.is_finite() && y.is_finite()) {
        return;
    }
    let r = (config.physics.ball_size * 7.0 * v.scale).max(2.5);
    c.disc(x, y, r + 1.0, BALL_EDGE);
    c.disc(x, y, r, BALL);
}

/// Clock of a cycle as M:SS.T (match time, `cycle_ms` per cycle).
pub fn clock_text(cycle: u32, cycle_ms: u32) -> String {
    let tenths = cycle as u64 * cycle_ms as u64 / 100;
    let (minutes, rest) = (tenths / 600, tenths % 600);
    format!("{}:{:02}.{}", minutes, rest / 10, rest % 10)
}

fn draw_hud(c: &mut Canvas, config: &MatchConfig, state: &MatchState, v: &View) {
    let s = ((c.height.min(c.width * 2 / 3)) / 200).max(1);
    let score = format!("HOME {} - {} AWAY", state.score[0], state.score[1]);
    let clock = clock_text(state.cycle, config.cycle_ms);
    let cycle = format!("CYCLE {}/{}", state.cycle, config.max_cycles);
    let pad = 2.0 * s as f32;
    let h = 5.0 * s as f32 + 2.0 * pad;
    // The panel sits in the top margin above the field when there is room.
    let (_, field_top) = v.px(0.0, config.field.half_width());
    let top = ((field_top - h) * 0.5).max(0.0).round();
    let sw = text_width(&score, s) as f32;
    let mid = c.width as f32 * 0.5;
    c.shade_rect(
        mid - sw * 0.5 - 2.0 * pad,
        top,
        mid + sw * 0.5 + 2.0 * pad,
        top + h,
        PANEL,
        0.75,
    );
    // Team colour chips beside the names.
    let chip = 5.0 * s as f32;
    c.fill_rect(
        mid - sw * 0.5 - 2.0 * pad - chip,
        top,
        mid - sw * 0.5 - 2.0 * pad,
        top + h,
        HOME_COLOR,
    );
    c.fill_rect(
        mid + sw * 0.5 + 2.0 * pad,
        top,
        mid + sw * 0.5 + 2.0 * pad + chip,
        top + h,
        AWAY_COLOR,
    );
    c.text(mid - sw * 0.5, top + pad, s, &score, TEXT);
    let cw = text_width(&clock, s) as f32;
    let right = c.width as f32 - 2.0 * pad - cw;
    c.shade_rect(right - pad, top, right + cw + pad, top + h, PANEL, 0.75);
    c.text(right, top + pad, s, &clock, TEXT);
    let yw = text_width(&cycle, s) as f32;
    c.shade_rect(
        2.0 * pad - pad,
        top,
        2.0 * pad + yw + pad,
        top + h,
        PANEL,
        0.75,
    );
    c.text(2.0 * pad, top + pad, s, &cycle, TEXT);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::Match;
    use glam::Vec2;

    fn frame(state: &MatchState, config: &MatchConfig) -> Vec<u8> {
        render_rgb_vec(config, state, DEFAULT_WIDTH, DEFAULT_HEIGHT).unwrap()
    }

    fn pixel(f: &[u8], x: usize, y: usize) -> Rgb {
        let i = (y * DEFAULT_WIDTH + x) * 3;
        [f[i], f[i + 1], f[i + 2]]
    }

    #[test]
    fn draws_teams_in_their_colours_where_they_stand() {
        let config = MatchConfig::default();
        let game = Match::new(config.clone(), 1).unwrap();
        let state = game.state().clone();
        let f = frame(&state, &config);
        let v = View::fit(&config, DEFAULT_WIDTH, DEFAULT_HEIGHT);
        // Player 2 of each team (not the keeper, whose number covers the centre).
        for (i, want) in [(2usize, HOME_COLOR), (13, AWAY_COLOR)] {
            let p = state.players[i].pos;
            // A point inside the disc, off its centre and away from the number and tick.
            let (x, y) = v.px(p.x, p.y);
            let r = player_radius(&v);
            let got = pixel(&f, (x - r * 0.45) as usize, (y + r * 0.45) as usize);
            assert_eq!(got, want, "player {i} at {p:?}");
        }
        // The centre spot is a line colour, the ball on it is white.
        let (bx, by) = v.px(0.0, 0.0);
        assert_eq!(pixel(&f, bx as usize, by as usize), BALL);
    }

    #[test]
    fn moving_the_ball_changes_the_frame_there() {
        let config = MatchConfig::default();
        let game = Match::new(config.clone(), 1).unwrap();
        let mut state = game.state().clone();
        state.ball.pos = Vec2::new(20.0, 10.0);
        let f = frame(&state, &config);
        let v = View::fit(&config, DEFAULT_WIDTH, DEFAULT_HEIGHT);
        let (bx, by) = v.px(20.0, 10.0);
        assert_eq!(pixel(&f, bx as usize, by as usize), BALL);
        let (ox, oy) = v.px(0.0, 0.0);
        assert_ne!(pixel(&f, ox as usize, oy as usize), BALL);
    }

    #[test]
    fn score_is_drawn_and_changes_the_hud() {
        let config = MatchConfig::default();
        let game = Match::new(config.clone(), 1).unwrap();
        let mut state = game.state().clone();
        let a = frame(&state, &config);
        state.score = [3, 1];
        let b = frame(&state, &config);
        let v = View::fit(&config, DEFAULT_WIDTH, DEFAULT_HEIGHT);
        let (_, field_top) = v.px(0.0, config.field.half_width());
        let rows = field_top as usize * DEFAULT_WIDTH * 3;
        assert_ne!(
            a[..rows],
            b[..rows],
            "the score panel above the field changed"
        );
        assert_eq!(a[rows..], b[rows..], "nothing else changed");
    }

    #[test]
    fn rejects_bad_sizes_and_buffers() {
        let config = MatchConfig::default();
        let game = Match::new(config.clone(), 1).unwrap();
        let s = game.state();
        assert!(matches!(
            render_rgb_vec(&config, s, 4, 100),
            Err(RenderError::BadSize { .. })
        ));
        let mut small = vec![0u8; 10];
        assert!(matches!(
            render_rgb(&config, s, 32, 32, &mut small),
            Err(RenderError::WrongBuffer { .. })
        ));
        let mut other = s.clone();
        other.players.pop();
        assert!(matches!(
            render_rgb_vec(&config, &other, 64, 64),
            Err(RenderError::WrongPlayers { .. })
        ));
    }

    #[test]
    fn odd_states_and_tiny_frames_do_not_panic() {
        let config = MatchConfig {
            players_per_team: 30,
            ..MatchConfig::default()
        };
        let game = Match::new(config.clone(), 1).unwrap();
        let mut state = game.state().clone();
        state.players[0].pos = Vec2::new(f32::NAN, 1.0);
        state.players[1].pos = Vec2::new(1e9, -1e9);
        state.players[2].dir = f32::INFINITY;
        state.ball.pos = Vec2::new(-1e30, 0.0);
        state.cycle = u32::MAX;
        state.score = [u32::MAX, 0];
        for (w, h) in [(16, 16), (17, 300), (1000, 16), (1920, 1080)] {
            render_rgb_vec(&config, &state, w, h).unwrap();
        }
    }

    #[test]
    fn clock_counts_match_time() {
        assert_eq!(clock_text(0, 200), "0:00.0");
        assert_eq!(clock_text(171, 200), "0:34.2");
        assert_eq!(clock_text(300, 200), "1:00.0");
    }
}
