"""Numba kernels of :mod:`gaitcore.estimators.best` (no Python per-sample loops; all compiled, cached).

The kernels:

:func:`quasi_static_kernel`, :func:`measurement_kernel`
    Per-sample inputs of the stages below in one pass each (no (n, 3) temporaries).

:func:`gravity_direction_kernel`
    Propagates the direction of gravity ("up", the unit specific force at rest) in the sagittal sensor frame
    with all three gyro axes, ``du/dt = −ω × u`` (exact rotation per sample), pulled gently toward the
    measured specific-force direction on quasi-static samples about the *in-plane* axes only (the
    out-of-plane part of u; the sagittal tilt itself is left to the smoother), with an integral term for the
    x/y gyro biases. It returns the per-sample increment of the sagittal tilt ``atan2(u_x, u_y)`` caused by
    the gyro alone: that is the sagittal rate with the 3-D geometry of turns accounted for.
:func:`tilt_smoother_kernel`
    Extended Kalman filter + Rauch–Tung–Striebel smoother on ``x = (φ, δb_gz, b_ax, b_ay)`` with the
    per-sample measurement noise given by the caller (inflated away from quasi-static samples).
:func:`stride_sums_kernel`
    Per stride window, the sum of the specific force turned into the inertial frame with the estimate (for
    :func:`gaitcore.estimators.best.stride_gravity_correction_rad`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from gaitcore.conventions import G_MPS2
from gaitcore.jit import njit
from gaitcore.types import FloatArray


@njit(cache=True, nogil=True, fastmath=True, error_model="numpy")
def gravity_direction_kernel(
    gyr_radps: FloatArray,
    acc_mps2: FloatArray,
    gyr_bias_radps: FloatArray,
    acc_bias_mps2: FloatArray,
    weight: FloatArray,
    dt_s: float,
    u0: FloatArray,
    gain_per_s: float,
    bias_gain_per_s2: float,
    vertical_rate_scale_radps: float,
    dphi_out: FloatArray,
    u_out: FloatArray,
    bias_xy_out: FloatArray,
) -> None:
    """Three-axis propagation of gravity's direction and the gyro-only increments of the sagittal tilt.

    Parameters
    ----------
    gyr_radps : (n, 3) float64
        Angular rate in the sagittal sensor frame, rad/s.
    acc_mps2 : (n, 3) float64
        Specific force in the sagittal sensor frame, m/s².
    gyr_bias_radps, acc_bias_mps2 : (3,) float64
        The biases known so far (standing means), subtracted from every sample.
    weight : (n,) float64
        Quasi-static weight in [0, 1] of each sample (1 = the specific force is gravity alone).
    dt_s : float
        Sample interval, s.
    u0 : (3,) float64
        Unit "up" direction at the first sample.
    gain_per_s : float
        Proportional pull of u toward the measured direction (out-of-plane part only), 1/s.
    bias_gain_per_s2 : float
        Integral gain estimating the residual x/y gyro biases, 1/s².
    vertical_rate_scale_radps : float
        The weight is further multiplied by ``exp(−½ (ω·u / scale)²)``: no correction while the limb turns
        about the vertical (a turn's centripetal acceleration is lateral). 0 disables this factor.
    dphi_out : (n,) float64
        Output: ``wrap(atan2(u_x, u_y)`` after the gyro rotation of sample k ``− before)``, rad.
    u_out : (n, 3) float64
        Output: u at each sample (before its rotation); pass a (0, 3) array not to store it.
    bias_xy_out : (n, 2) float64
        Output: residual x/y gyro-bias estimate, rad/s; pass a (0, 2) array not to store it.
    """
    n = gyr_radps.shape[0]
    store_u = u_out.shape[0] > 0
    store_b = bias_xy_out.shape[0] > 0
    ux = u0[0]
    uy = u0[1]
    uz = u0[2]
    bx = gyr_bias_radps[0]
    by = gyr_bias_radps[1]
    bz = gyr_bias_radps[2]
    two_pi = 2.0 * math.pi
    for k in range(n):
        if store_u:
            u_out[k, 0] = ux
            u_out[k, 1] = uy
            u_out[k, 2] = uz
        if store_b:
            bias_xy_out[k, 0] = bx - gyr_bias_radps[0]
            bias_xy_out[k, 1] = by - gyr_bias_radps[1]
        # correction (rotation about in-plane axes only): e = u × a_dir, keep e_x, e_y
        ex = 0.0
        ey = 0.0
        w = weight[k]
        if vertical_rate_scale_radps > 0.0:
            wv = (
                (gyr_radps[k, 0] - gyr_bias_radps[0]) * ux
                + (gyr_radps[k, 1] - gyr_bias_radps[1]) * uy
                + (gyr_radps[k, 2] - bz) * uz
            ) / vertical_rate_scale_radps
            w *= math.exp(-0.5 * wv * wv)
        if w > 0.0:
            ax = acc_mps2[k, 0] - acc_bias_mps2[0]
            ay = acc_mps2[k, 1] - acc_bias_mps2[1]
            az = acc_mps2[k, 2] - acc_bias_mps2[2]
            na = math.sqrt(ax * ax + ay * ay + az * az)
            if na > 1e-9:
                ax /= na
                ay /= na
                az /= na
                # the vector (u × a) is the axis that rotates the *estimate's frame*; with u̇ = −ω × u a
                # rotation rate ω_c = −(u × a) · g moves u toward a.
                ex = w * (uy * az - uz * ay)
                ey = w * (uz * ax - ux * az)
        # integral term: the bias estimate grows where the correction keeps pulling one way, so that it takes
        # over the proportional term's work (ω = gyro − b − gain e: b += k_i e reinforces −gain e)
        bx += bias_gain_per_s2 * dt_s * ex
        by += bias_gain_per_s2 * dt_s * ey
        ex *= gain_per_s
        ey *= gain_per_s
        # rotation vector of the step k → k+1: trapezoid + two-sample coning term (ω_k × ω_{k+1}) dt² / 12
        k1 = k + 1 if k + 1 < n else k
        ax0 = gyr_radps[k, 0] - bx - ex
        ay0 = gyr_radps[k, 1] - by - ey
        az0 = gyr_radps[k, 2] - bz
        ax1 = gyr_radps[k1, 0] - bx - ex
        ay1 = gyr_radps[k1, 1] - by - ey
        az1 = gyr_radps[k1, 2] - bz
        wx = 0.5 * (ax0 + ax1) + (ay0 * az1 - az0 * ay1) * dt_s / 12.0
        wy = 0.5 * (ay0 + ay1) + (az0 * ax1 - ax0 * az1) * dt_s / 12.0
        wz = 0.5 * (az0 + az1) + (ax0 * ay1 - ay0 * ax1) * dt_s / 12.0
        # exact rotation of u by −|ω| dt about ω̂ (Rodrigues)
        wn = math.sqrt(wx * wx + wy * wy + wz * wz)
        phi_before = math.atan2(ux, uy)
        if wn > 1e-12:
            ang = -wn * dt_s
            kx = wx / wn
            ky = wy / wn
            kz = wz / wn
            c = math.cos(ang)
            s = math.sin(ang)
            dot = kx * ux + ky * uy + kz * uz
            cx = ky * uz - kz * uy
            cy = kz * ux - kx * uz
            cz = kx * uy - ky * ux
            nx = ux * c + cx * s + kx * dot * (1.0 - c)
            ny = uy * c + cy * s + ky * dot * (1.0 - c)
            nz = uz * c + cz * s + kz * dot * (1.0 - c)
            nn = math.sqrt(nx * nx + ny * ny + nz * nz)
            ux = nx / nn
            uy = ny / nn
            uz = nz / nn
        d = math.atan2(ux, uy) - phi_before
        d = d - two_pi * math.floor((d + math.pi) / two_pi)
        dphi_out[k] = d


@njit(cache=True, nogil=True, fastmath=True, error_model="numpy")
def quasi_static_kernel(
    acc_mps2: FloatArray,
    gyr_radps: FloatArray,
    acc_bias_mps2: FloatArray,
    gyr_bias_radps: FloatArray,
    dt_s: float,
    acc_scale_mps2: float,
    rate_scale_radps: float,
    weight_out: FloatArray,
    dphi_planar_out: FloatArray,
) -> None:
    """The quasi-static weight and the planar tilt increments of every sample, in one pass.

    Parameters
    ----------
    acc_mps2, gyr_radps : (n, 3) float64
        Specific force, m/s², and angular rate, rad/s, in the sagittal sensor frame.
    acc_bias_mps2, gyr_bias_radps : (3,) float64
        The biases known so far, subtracted.
    dt_s : float
        Sample interval, s.
    acc_scale_mps2, rate_scale_radps : float
        Scales a₀, ω₀ of ``w = exp(−½((|‖f‖ − G| / a₀)² + (‖ω‖ / ω₀)²))``.
    weight_out : (n,) float64
        Output: w.
    dphi_planar_out : (n,) float64
        Output: the trapezoid ``½ (ω_z,k + ω_z,k+1) dt`` (the last sample: ``ω_z dt``), rad.
    """
    n = acc_mps2.shape[0]
    for k in range(n):
        ax = acc_mps2[k, 0] - acc_bias_mps2[0]
        ay = acc_mps2[k, 1] - acc_bias_mps2[1]
        az = acc_mps2[k, 2] - acc_bias_mps2[2]
        gx = gyr_radps[k, 0] - gyr_bias_radps[0]
        gy = gyr_radps[k, 1] - gyr_bias_radps[1]
        gz = gyr_radps[k, 2] - gyr_bias_radps[2]
        a = abs(math.sqrt(ax * ax + ay * ay + az * az) - G_MPS2) / acc_scale_mps2
        r = math.sqrt(gx * gx + gy * gy + gz * gz) / rate_scale_radps
        weight_out[k] = math.exp(-0.5 * (a * a + r * r))
        if k + 1 < n:
            dphi_planar_out[k] = 0.5 * (gz + (gyr_radps[k + 1, 2] - gyr_bias_radps[2])) * dt_s
        else:
            dphi_planar_out[k] = gz * dt_s


@njit(cache=True, nogil=True, fastmath=True, error_model="numpy")
def measurement_kernel(
    acc_mps2: FloatArray,
    rate_radps: FloatArray,
    accel_radps2: FloatArray,
    coefficients_m: FloatArray,
    sigma0_mps2: float,
    k_norm: float,
    k_rate_mps2_per_radps: float,
    k_accel_mps2_per_radps2: float,
    gate_sigma_mps2: float,
    no_correction_sigma_mps2: float,
    y_out: FloatArray,
    sigma_out: FloatArray,
) -> None:
    """The smoother's measurements and their noise, in one pass.

    ``y = f_xy − â_dyn`` with ``â_dyn = c₁ φ̈ + c₂ φ̇²`` (coefficients per rate sign, as
    :func:`gaitcore.estimators.best.predict_dynamic_mps2`) and
    ``σ = σ₀ + k_norm |‖y‖ − G| + k_rate |φ̇| + k_accel |φ̈|``, set to ``no_correction_sigma_mps2`` above
    ``gate_sigma_mps2``.

    Parameters
    ----------
    acc_mps2 : (n, 3) float64
        Specific force (x, y used), m/s².
    rate_radps, accel_radps2 : (n,) float64
        φ̇, rad/s, and φ̈, rad/s².
    coefficients_m : (2, 2, 2) float64
        ``[phase, (c₁, c₂), (x, y)]`` (zeros: no dynamic model).
    y_out : (n, 2) float64
        Output: y, m/s².
    sigma_out : (n,) float64
        Output: σ, m/s².
    """
    n = acc_mps2.shape[0]
    for k in range(n):
        w = rate_radps[k]
        dw = accel_radps2[k]
        ph = 0 if w >= 0.0 else 1
        w2 = w * w
        yx = acc_mps2[k, 0] - (coefficients_m[ph, 0, 0] * dw + coefficients_m[ph, 1, 0] * w2)
        yy = acc_mps2[k, 1] - (coefficients_m[ph, 0, 1] * dw + coefficients_m[ph, 1, 1] * w2)
        y_out[k, 0] = yx
        y_out[k, 1] = yy
        s = (
            sigma0_mps2
            + k_norm * abs(math.sqrt(yx * yx + yy * yy) - G_MPS2)
            + k_rate_mps2_per_radps * abs(w)
            + k_accel_mps2_per_radps2 * abs(dw)
        )
        sigma_out[k] = no_correction_sigma_mps2 if s > gate_sigma_mps2 else s


@njit(cache=True, nogil=True, fastmath=True, error_model="numpy")
def _inv4(A: FloatArray, out: FloatArray) -> None:
    """Inverse of a 4×4 matrix by cofactors (branch-free; A is SPD here, so well conditioned)."""
    a00, a01, a02, a03 = A[0, 0], A[0, 1], A[0, 2], A[0, 3]
    a10, a11, a12, a13 = A[1, 0], A[1, 1], A[1, 2], A[1, 3]
    a20, a21, a22, a23 = A[2, 0], A[2, 1], A[2, 2], A[2, 3]
    a30, a31, a32, a33 = A[3, 0], A[3, 1], A[3, 2], A[3, 3]
    s0 = a00 * a11 - a10 * a01
    s1 = a00 * a12 - a10 * a02
    s2 = a00 * a13 - a10 * a03
    s3 = a01 * a12 - a11 * a02
    s4 = a01 * a13 - a11 * a03
    s5 = a02 * a13 - a12 * a03
    c5 = a22 * a33 - a32 * a23
    c4 = a21 * a33 - a31 * a23
    c3 = a21 * a32 - a31 * a22
    c2 = a20 * a33 - a30 * a23
    c1 = a20 * a32 - a30 * a22
    c0 = a20 * a31 - a30 * a21
    inv_det = 1.0 / (s0 * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0)
    out[0, 0] = (a11 * c5 - a12 * c4 + a13 * c3) * inv_det
    out[0, 1] = (-a01 * c5 + a02 * c4 - a03 * c3) * inv_det
    out[0, 2] = (a31 * s5 - a32 * s4 + a33 * s3) * inv_det
    out[0, 3] = (-a21 * s5 + a22 * s4 - a23 * s3) * inv_det
    out[1, 0] = (-a10 * c5 + a12 * c2 - a13 * c1) * inv_det
    out[1, 1] = (a00 * c5 - a02 * c2 + a03 * c1) * inv_det
    out[1, 2] = (-a30 * s5 + a32 * s2 - a33 * s1) * inv_det
    out[1, 3] = (a20 * s5 - a22 * s2 + a23 * s1) * inv_det
    out[2, 0] = (a10 * c4 - a11 * c2 + a13 * c0) * inv_det
    out[2, 1] = (-a00 * c4 + a01 * c2 - a03 * c0) * inv_det
    out[2, 2] = (a30 * s4 - a31 * s2 + a33 * s0) * inv_det
    out[2, 3] = (-a20 * s4 + a21 * s2 - a23 * s0) * inv_det
    out[3, 0] = (-a10 * c3 + a11 * c1 - a12 * c0) * inv_det
    out[3, 1] = (a00 * c3 - a01 * c1 + a02 * c0) * inv_det
    out[3, 2] = (-a30 * s3 + a31 * s1 - a32 * s0) * inv_det
    out[3, 3] = (a20 * s3 - a21 * s1 + a22 * s0) * inv_det


_SMOOTHER_BLOCK = 1024
"""Samples per checkpointed block of :func:`tilt_smoother_kernel`'s backward pass."""


@njit(cache=True, nogil=True, fastmath=True, error_model="numpy")
def tilt_smoother_kernel(
    dphi_rad: FloatArray,
    y_mps2: FloatArray,
    sigma_mps2: FloatArray,
    dt_s: float,
    x0: FloatArray,
    P0: FloatArray,
    q_diag: FloatArray,
    smooth_covariance: bool,
    x_out: FloatArray,
    std_out: FloatArray,
    res_out: FloatArray,
) -> None:
    """EKF + RTS smoother of ``x = (φ, δb_gz, b_ax, b_ay)`` over n samples.

    Model (forward Euler at dt)::

        φ_{k+1} = φ_k + Δφ_k − dt · δb_gz,k        δb_gz, b_ax, b_ay: random walks
        y_k     = (G sin φ_k + b_ax,k, G cos φ_k + b_ay,k) + v_k,   v_k ~ N(0, σ_k² I)

    Parameters
    ----------
    dphi_rad : (n,) float64
        Gyro-only tilt increment of each sample, rad (``Δφ_k``).
    y_mps2 : (n, 2) float64
        Sagittal specific force with the predicted dynamic acceleration removed, m/s².
    sigma_mps2 : (n,) float64
        Measurement noise std of each sample, m/s² (``inf`` or very large: no correction).
    dt_s : float
        Sample interval, s.
    x0 : (4,) float64
        Prior mean at the first sample.
    P0 : (4, 4) float64
        Prior covariance.
    q_diag : (4,) float64
        Process-noise spectral densities (rad²/s, rad²/s³, m²/s⁵, m²/s⁵); Q = diag(q) · dt.
    smooth_covariance : bool
        Also smooth the covariance (for ``std_out``); False leaves ``std_out`` as the filtered std.
    x_out : (n, 4) float64
        Output: smoothed state.
    std_out : (n, 4) float64
        Output: smoothed standard deviation of each state; pass a (0, 4) array not to compute it.
    res_out : (n, 2) float64
        Output: residual ``y − h(x̂_smoothed)``, m/s².
    """
    n = dphi_rad.shape[0]
    # Forward pass in blocks, keeping only each block's starting (predicted) state; the backward pass
    # recomputes one block's filtered states at a time (checkpointing: O(n / B) memory instead of O(n)).
    blk = _SMOOTHER_BLOCK
    nb = (n + blk - 1) // blk
    cx = np.empty((nb, 4))
    cP = np.empty((nb, 4, 4))
    xf = np.empty((blk, 4))
    Pf = np.empty((blk, 10))
    x = x0.copy()
    P = P0.copy()
    H = np.zeros((2, 4))
    PHt = np.empty((4, 2))
    K = np.empty((4, 2))
    Pn = np.empty((4, 4))
    for b in range(nb):
        for i in range(4):
            cx[b, i] = x[i]
            for j in range(4):
                cP[b, i, j] = P[i, j]
        _filter_block(
            b * blk,
            min(n, (b + 1) * blk),
            x,
            P,
            dphi_rad,
            y_mps2,
            sigma_mps2,
            dt_s,
            q_diag,
            xf,
            Pf,
            H,
            PHt,
            K,
            Pn,
        )
    # ---- RTS backward pass
    xs = np.empty(4)
    Ps = np.empty((4, 4))
    Pk = np.empty((4, 4))
    Pp = np.empty((4, 4))
    Pp_inv = np.empty((4, 4))
    C = np.empty((4, 4))
    tmp = np.empty((4, 4))
    dx = np.empty(4)
    xp = np.empty(4)
    xk = np.empty(4)
    for b in range(nb - 1, -1, -1):
        k0 = b * blk
        k1 = min(n, k0 + blk)
        for i in range(4):
            x[i] = cx[b, i]
            for j in range(4):
                P[i, j] = cP[b, i, j]
        _filter_block(k0, k1, x, P, dphi_rad, y_mps2, sigma_mps2, dt_s, q_diag, xf, Pf, H, PHt, K, Pn)
        for k in range(k1 - 1, k0 - 1, -1):
            if k == n - 1:
                for i in range(4):
                    xs[i] = xf[k - k0, i]
                _unpack_sym4(Pf, k - k0, Ps)
                _write_out(xs, Ps, y_mps2, n - 1, x_out, std_out, res_out)
                continue
            _unpack_sym4(Pf, k - k0, Pk)
            for i in range(4):
                xk[i] = xf[k - k0, i]
            _predict_cov(Pk, dt_s, q_diag, Pp)
            _inv4(Pp, Pp_inv)
            # P_k Fᵀ: column 0 of Fᵀ row... (P Fᵀ)[i, j] = Σ_l P[i, l] F[j, l]; F = I + (−dt) e0 e1ᵀ
            for i in range(4):
                for j in range(4):
                    tmp[i, j] = Pk[i, j]
                tmp[i, 0] = Pk[i, 0] - dt_s * Pk[i, 1]
            for i in range(4):
                for j in range(4):
                    acc = 0.0
                    for m in range(4):
                        acc += tmp[i, m] * Pp_inv[m, j]
                    C[i, j] = acc
            for i in range(4):
                xp[i] = xk[i]
            xp[0] = xk[0] + dphi_rad[k] - dt_s * xk[1]
            for i in range(4):
                dx[i] = xs[i] - xp[i]
            for i in range(4):
                acc = xk[i]
                for j in range(4):
                    acc += C[i, j] * dx[j]
                xs[i] = acc
            if not smooth_covariance:
                for i in range(4):
                    for j in range(4):
                        Ps[i, j] = Pk[i, j]
                _write_out(xs, Ps, y_mps2, k, x_out, std_out, res_out)
                continue
            # Ps ← Pk + C (Ps − Pp) Cᵀ
            for i in range(4):
                for j in range(4):
                    Pp[i, j] = Ps[i, j] - Pp[i, j]
            for i in range(4):
                for j in range(4):
                    acc = 0.0
                    for m in range(4):
                        acc += C[i, m] * Pp[m, j]
                    tmp[i, j] = acc
            for i in range(4):
                for j in range(4):
                    acc = Pk[i, j]
                    for m in range(4):
                        acc += tmp[i, m] * C[j, m]
                    Ps[i, j] = acc
            _write_out(xs, Ps, y_mps2, k, x_out, std_out, res_out)


@njit(cache=True, nogil=True, fastmath=True, error_model="numpy")
def _filter_block(
    k0: int,
    k1: int,
    x: FloatArray,
    P: FloatArray,
    dphi_rad: FloatArray,
    y_mps2: FloatArray,
    sigma_mps2: FloatArray,
    dt_s: float,
    q_diag: FloatArray,
    xf: FloatArray,
    Pf: FloatArray,
    H: FloatArray,
    PHt: FloatArray,
    K: FloatArray,
    Pn: FloatArray,
) -> None:
    """EKF over samples k0 … k1−1 from the predicted (x, P) at k0; filtered states into ``xf[k − k0]`` and
    ``Pf[k − k0]`` (upper triangle), (x, P) left predicted at k1. The one code path of both passes, so the
    backward pass's recomputation repeats the forward pass bit for bit."""  # noqa: D205, D209 (a kernel's docstring is part of its digest)
    for k in range(k0, k1):
        # ---- measurement update at k
        s = sigma_mps2[k]
        if s < 1e6:
            sp = math.sin(x[0])
            cp = math.cos(x[0])
            H[0, 0] = G_MPS2 * cp
            H[0, 2] = 1.0
            H[1, 0] = -G_MPS2 * sp
            H[1, 3] = 1.0
            e0 = y_mps2[k, 0] - (G_MPS2 * sp + x[2])
            e1 = y_mps2[k, 1] - (G_MPS2 * cp + x[3])
            for i in range(4):
                PHt[i, 0] = P[i, 0] * H[0, 0] + P[i, 2]
                PHt[i, 1] = P[i, 0] * H[1, 0] + P[i, 3]
            r = s * s
            s00 = H[0, 0] * PHt[0, 0] + PHt[2, 0] + r
            s01 = H[0, 0] * PHt[0, 1] + PHt[2, 1]
            s10 = H[1, 0] * PHt[0, 0] + PHt[3, 0]
            s11 = H[1, 0] * PHt[0, 1] + PHt[3, 1] + r
            det = s00 * s11 - s01 * s10
            i00 = s11 / det
            i01 = -s01 / det
            i10 = -s10 / det
            i11 = s00 / det
            for i in range(4):
                K[i, 0] = PHt[i, 0] * i00 + PHt[i, 1] * i10
                K[i, 1] = PHt[i, 0] * i01 + PHt[i, 1] * i11
            for i in range(4):
                x[i] += K[i, 0] * e0 + K[i, 1] * e1
            # P ← P − K (H P) with H P = PHtᵀ
            for i in range(4):
                for j in range(4):
                    Pn[i, j] = P[i, j] - (K[i, 0] * PHt[j, 0] + K[i, 1] * PHt[j, 1])
            for i in range(4):
                for j in range(i, 4):
                    v = 0.5 * (Pn[i, j] + Pn[j, i])
                    P[i, j] = v
                    P[j, i] = v
        t = 0
        for i in range(4):
            xf[k - k0, i] = x[i]
            for j in range(i, 4):
                Pf[k - k0, t] = P[i, j]
                t += 1
        # ---- time update k → k+1: F = I with F[0, 1] = −dt
        x[0] = x[0] + dphi_rad[k] - dt_s * x[1]
        _predict_cov(P, dt_s, q_diag, Pn)
        for i in range(4):
            for j in range(4):
                P[i, j] = Pn[i, j]


@njit(cache=True, nogil=True, fastmath=True, error_model="numpy")
def _unpack_sym4(packed: FloatArray, k: int, out: FloatArray) -> None:
    """``out`` (4, 4) from the row-major upper triangle ``packed[k]`` (10,)."""
    t = 0
    for i in range(4):
        for j in range(i, 4):
            v = packed[k, t]
            out[i, j] = v
            out[j, i] = v
            t += 1


@njit(cache=True, nogil=True, fastmath=True, error_model="numpy")
def _predict_cov(P: FloatArray, dt_s: float, q_diag: FloatArray, out: FloatArray) -> None:
    """``out = F P Fᵀ + diag(q) dt`` with F = I except F[0, 1] = −dt."""
    for i in range(4):
        for j in range(4):
            out[i, j] = P[i, j]
    for j in range(4):
        out[0, j] = P[0, j] - dt_s * P[1, j]
    for i in range(4):
        out[i, 0] = out[i, 0] - dt_s * (P[i, 1] if i != 0 else (P[0, 1] - dt_s * P[1, 1]))
    for i in range(4):
        out[i, i] += q_diag[i] * dt_s


@njit(cache=True, nogil=True, fastmath=True, error_model="numpy")
def _write_out(
    xs: FloatArray,
    Ps: FloatArray,
    y_mps2: FloatArray,
    k: int,
    x_out: FloatArray,
    std_out: FloatArray,
    res_out: FloatArray,
) -> None:
    store_std = std_out.shape[0] > 0
    for i in range(4):
        x_out[k, i] = xs[i]
        if store_std:
            std_out[k, i] = math.sqrt(max(Ps[i, i], 0.0))
    res_out[k, 0] = y_mps2[k, 0] - (G_MPS2 * math.sin(xs[0]) + xs[2])
    res_out[k, 1] = y_mps2[k, 1] - (G_MPS2 * math.cos(xs[0]) + xs[3])


@njit(cache=True, nogil=True, fastmath=True, error_model="numpy")
def stride_sums_kernel(
    phi_rad: FloatArray,
    acc_mps2: FloatArray,
    bias_acc_mps2: FloatArray,
    bias_col: int,
    gyr_radps: FloatArray,
    bias_gyr_xy_radps: FloatArray,
    start_idx: NDArray[np.int64],
    stop_idx: NDArray[np.int64],
    out: FloatArray,
) -> None:
    """Per window [start, stop): the sums of ``R(φ)(f − b)`` (x, y) and of the rate about the vertical.

    Parameters
    ----------
    phi_rad : (n,) float64
        Tilt estimate, rad.
    acc_mps2 : (n, 3) float64
        Specific force (x, y used), m/s².
    bias_acc_mps2 : (n, k) float64
        Accelerometer biases (b_x, b_y) in columns ``bias_col``, ``bias_col + 1``, m/s².
    bias_col : int
    gyr_radps : (n, 3) float64
        Angular rate (x, y used for the rate about the vertical ``ω_x sin φ + ω_y cos φ``), rad/s.
    bias_gyr_xy_radps : (2,) float64
        x/y gyro bias, rad/s.
    start_idx, stop_idx : (m,) int64
        Windows.
    out : (m, 3) float64
        Output: ``Σ F_x``, ``Σ F_y`` (m/s² · samples), ``Σ ω_vertical`` (rad/s · samples).
    """
    for w in range(start_idx.shape[0]):
        sx = 0.0
        sy = 0.0
        yaw_sum = 0.0
        for k in range(start_idx[w], stop_idx[w]):
            c = math.cos(phi_rad[k])
            s = math.sin(phi_rad[k])
            fx = acc_mps2[k, 0] - bias_acc_mps2[k, bias_col]
            fy = acc_mps2[k, 1] - bias_acc_mps2[k, bias_col + 1]
            sx += c * fx - s * fy
            sy += s * fx + c * fy
            yaw_sum += (gyr_radps[k, 0] - bias_gyr_xy_radps[0]) * s + (
                gyr_radps[k, 1] - bias_gyr_xy_radps[1]
            ) * c
        out[w, 0] = sx
        out[w, 1] = sy
        out[w, 2] = yaw_sum
