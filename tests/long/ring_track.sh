# ring_track.sh VTU C0:RHO ...: where the printed circles (reference centre
# (C0, 0) mm, radius RHO mm) are on the deformed top face of a 3D run. The
# VTU's vertex positions and displacements (raw appended Float64, read with
# od) of the top face, mirrored to the whole disk, are fitted by a weighted
# affine map around each of 72 points of a circle. Prints per circle:
#   c0_mm rho_mm centre_x_mm z_mm tilt_mm length_ratio
# with z the mean height of the circle (that of the last circle subtracted,
# positive in the direction the sheet bends), tilt half the height
# difference between its -x and +x sides (the cos theta amplitude, > 0 when
# the -x side is higher), length_ratio its deformed length over 2 pi RHO.
vtu=$1
shift
arr() { # NAME: "offset count" of a Float64 appended array
  local off
  off=$(head -c 4000 "$vtu" | grep -a -o "Name=\"$1\"[^>]*offset=\"[0-9]*\"" | sed 's/.*offset="\([0-9]*\)"/\1/')
  local start
  start=$(grep -abo '<AppendedData[^>]*>' "$vtu" | head -1 | awk -F: '{print $1 + length($2)}')
  # the raw block starts after the '_' that follows the tag
  local us
  us=$(tail -c +$((start + 1)) "$vtu" | grep -abo '_' | head -1 | cut -d: -f1)
  local base=$((start + us + 1))
  local n
  n=$(od -A n -t u4 -j $((base + off)) -N 4 "$vtu" | tr -d ' ')
  od -A n -v -t f8 -w24 -j $((base + off + 4)) -N "$n" "$vtu"
}
paste -d' ' <(arr Position) <(arr displacement_m) | awk -v rings="$*" '
function solve3(A, b, x,   i, j, k, p, t, f, M) {
  for (i = 1; i <= 3; i++) { for (j = 1; j <= 3; j++) M[i, j] = A[i, j]; M[i, 4] = b[i] }
  for (i = 1; i <= 3; i++) {
    p = i; for (k = i + 1; k <= 3; k++) if ((M[k, i] < 0 ? -M[k, i] : M[k, i]) > (M[p, i] < 0 ? -M[p, i] : M[p, i])) p = k
    for (j = 1; j <= 4; j++) { t = M[i, j]; M[i, j] = M[p, j]; M[p, j] = t }
    for (k = 1; k <= 3; k++) if (k != i) { f = M[k, i] / M[i, i]; for (j = 1; j <= 4; j++) M[k, j] -= f * M[i, j] }
  }
  for (i = 1; i <= 3; i++) x[i] = M[i, 4] / M[i, i]
}
{ n++; X[n] = $1 * 1e3; Y[n] = $2 * 1e3; Z[n] = $3 * 1e3; U[n] = $4 * 1e3; V[n] = $5 * 1e3; W[n] = $6 * 1e3
  if (n == 1 || Z[n] > zt) zt = Z[n]; if (n == 1 || X[n] < xmin) xmin = X[n]; if (n == 1 || Y[n] < ymin) ymin = Y[n] }
END {
  for (i = 1; i <= n; i++) if (Z[i] > zt - 1e-6) {
    for (img = 0; img < 4; img++) {
      mx = img % 2 ? -1 : 1; my = img >= 2 ? -1 : 1
      if ((mx < 0 && (xmin < -1e-9 || X[i] < 1e-9)) || (my < 0 && (ymin < -1e-9 || Y[i] < 1e-9))) continue
      m++; px[m] = mx * X[i]; py[m] = my * Y[i]; pu[m, 1] = mx * U[i]; pu[m, 2] = my * V[i]; pu[m, 3] = W[i]
    }
  }
  nr = split(rings, R, " ")
  for (q = 1; q <= nr; q++) {
    split(R[q], cr, ":"); c0 = cr[1]; rho = cr[2]; sx = 0; sz = 0; sa = 0; len = 0
    for (s = 0; s < 72; s++) {
      t = 2 * 3.14159265358979 * s / 72; x = c0 + rho * cos(t); y = rho * sin(t)
      # the 8 nearest top vertices, weighted 1 / d^2
      for (k = 1; k <= 8; k++) bd[k] = 1e30
      for (j = 1; j <= m; j++) {
        d = (px[j] - x) ^ 2 + (py[j] - y) ^ 2
        if (d >= bd[8]) continue
        for (k = 8; k > 1 && bd[k - 1] > d; k--) { bd[k] = bd[k - 1]; bi[k] = bi[k - 1] }
        bd[k] = d; bi[k] = j
      }
      for (c = 1; c <= 3; c++) {
        delete A; delete b
        for (k = 1; k <= 8; k++) {
          j = bi[k]; w = 1 / (bd[k] + 1e-12); e[1] = 1; e[2] = px[j] - x; e[3] = py[j] - y
          for (a1 = 1; a1 <= 3; a1++) { b[a1] += w * e[a1] * pu[j, c]; for (a2 = 1; a2 <= 3; a2++) A[a1, a2] += w * e[a1] * e[a2] }
        }
        solve3(A, b, sol); uu[c] = sol[1]
      }
      qx[s] = x + uu[1]; qy[s] = y + uu[2]; qz[s] = zt + uu[3]
      sx += qx[s]; sz += qz[s]; sa += qz[s] * cos(t)
    }
    for (s = 0; s < 72; s++) { p = (s + 71) % 72; len += sqrt((qx[s] - qx[p]) ^ 2 + (qy[s] - qy[p]) ^ 2 + (qz[s] - qz[p]) ^ 2) }
    cx[q] = sx / 72; cz[q] = sz / 72; ca[q] = sa / 36; cl[q] = len / (2 * 3.14159265358979 * rho)
  }
  # heights positive in the direction the sheet bends (the first circle
  # is the innermost: its side of the last one)
  sg = cz[1] < cz[nr] ? -1 : 1
  for (q = 1; q <= nr; q++) { split(R[q], cr, ":"); printf "%s %s %.4f %.4f %.4f %.5f\n", cr[1], cr[2], cx[q], sg * (cz[q] - cz[nr]), -sg * ca[q], cl[q] }
}'
