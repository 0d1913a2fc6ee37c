// Polygon obstacles as the engine takes them (engine/src/geometry.cpp, PolygonShape): at least
// three vertices, in either order, forming a strictly convex polygon (no dent, no three
// vertices on a line, no area of zero). The page refuses an edit that breaks this, and says why.

const cross = (o, a, b) => (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);

// Why these vertices are not a polygon the engine accepts, or '' when they are. Vertex numbers
// count from 1, as the selection panel's list does.
export function polygonProblem(vs) {
  const n = vs.length;
  if (n < 3) return `a polygon needs at least 3 vertices (it has ${n})`;
  let area2 = 0;
  for (let i = 0; i < n; i++) area2 += cross([0, 0], vs[i], vs[(i + 1) % n]);
  if (!(Math.abs(area2) > 0)) return 'the polygon would have no area';
  const sign = Math.sign(area2);
  let turning = 0;
  for (let i = 0; i < n; i++) {
    const a = vs[i], b = vs[(i + 1) % n], c = vs[(i + 2) % n];
    if (sign * cross(a, b, c) <= 0) {
      return `the polygon would not be convex at vertex ${(i + 1) % n + 1}: the engine takes convex polygons only`;
    }
    turning += Math.abs(Math.atan2(cross(a, b, c), (b[0] - a[0]) * (c[0] - b[0]) + (b[1] - a[1]) * (c[1] - b[1])));
  }
  // every turn the same way but winding more than once (a star): it crosses itself
  if (turning > 3 * Math.PI) return 'the polygon would cross itself: the engine takes convex polygons only';
  return '';
}

// The polygon tool's next vertex `p` after `draft` (the vertices placed so far): why it is
// refused, or ''. The polygon so far, closed, must stay convex with it.
export function draftProblem(draft, p) {
  if (draft.some((v) => v[0] === p[0] && v[1] === p[1])) return 'a vertex is already there';
  if (draft.length < 2) return '';
  return polygonProblem([...draft, p]);
}
