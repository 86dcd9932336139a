# circle.awk: heights of a regular-grid height map (x_mm,y_mm,z_mm) on the
# circle of radius r (mm) about (cx, cy), n samples by bilinear
# interpolation; prints the number of local maxima whose rise from the
# neighbouring minima exceeds prom (mm) and, per maximum, its angle (deg)
# and height. Usage: awk -F, -v r=8 -v cx=0 -v cy=0 -f circle.awk map.csv
BEGIN { if (!n) n = 720; if (!prom) prom = 1e-3; h = 0 }
NR == 1 { next }
{ X[NR] = $1; Y[NR] = $2; Z[NR] = $3; if (NR == 2) { x0 = $1; y0 = $2 } if ($1 < x0) x0 = $1; if ($2 < y0) y0 = $2
  if (NR == 3 && !h) h = ($1 - X[2] > 0 ? $1 - X[2] : 0) }
END {
  if (!h) h = 0.25
  for (k = 2; k <= NR; k++) G[int((X[k] - x0) / h + 0.5) "," int((Y[k] - y0) / h + 0.5)] = Z[k]
  for (s = 0; s < n; s++) {
    t = 2 * 3.14159265358979 * s / n; x = cx + r * cos(t); y = cy + r * sin(t)
    u = (x - x0) / h; v = (y - y0) / h; i = int(u); j = int(v); fu = u - i; fv = v - j
    a = i "," j; b = (i + 1) "," j; c = i "," (j + 1); d = (i + 1) "," (j + 1)
    if (!(a in G) || !(b in G) || !(c in G) || !(d in G)) { print "circle leaves the map" > "/dev/stderr"; exit 1 }
    z[s] = (1 - fu) * (1 - fv) * G[a] + fu * (1 - fv) * G[b] + (1 - fu) * fv * G[c] + fu * fv * G[d]
  }
  # maxima with prominence: walk from each strict local max both ways to
  # the next higher sample; the drop on the way (the lower side) must exceed prom
  m = 0
  for (s = 0; s < n; s++) {
    zp = z[(s - 1 + n) % n]; zn = z[(s + 1) % n]
    if (!(z[s] > zp && z[s] >= zn)) continue
    lo1 = z[s]; for (q = 1; q < n; q++) { w = z[(s + q) % n]; if (w > z[s]) break; if (w < lo1) lo1 = w }
    lo2 = z[s]; for (q = 1; q < n; q++) { w = z[(s - q + n) % n]; if (w > z[s]) break; if (w < lo2) lo2 = w }
    p = z[s] - (lo1 > lo2 ? lo1 : lo2)
    if (p > prom) { m++; ang[m] = 360 * s / n; hz[m] = z[s] }
  }
  zmin = z[0]; zmax = z[0]; for (s = 0; s < n; s++) { if (z[s] < zmin) zmin = z[s]; if (z[s] > zmax) zmax = z[s] }
  printf "%d %.6f %.6f", m, zmin, zmax
  for (k = 1; k <= m; k++) printf " %.2f:%.5f", ang[k], hz[k]
  printf "\n"
}
