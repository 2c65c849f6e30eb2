// Remove edge 0 of a FOLD file with the FOLD reference library and print the lengths of every
// vertices_/edges_/faces_ array afterwards (JSON), so a test can check they stay aligned.
const fs = require("fs");
const FOLD = require("fold");

const fold = JSON.parse(fs.readFileSync(process.argv[2], "utf8"));
FOLD.filter.removeEdge(fold, 0);
const lengths = {};
for (const key of Object.keys(fold)) {
  if (/^(vertices|edges|faces)_/.test(key)) lengths[key] = fold[key].length;
}
process.stdout.write(JSON.stringify({ lengths, role0: fold["edges_leaffab:role"][0] }) + "\n");
