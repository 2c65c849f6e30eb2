// Check a crease-pattern graph (FOLD JSON: vertices_coords, edges_vertices, edges_assignment) with
// Rabbit Ear's own flat-foldability tests at their default tolerance; print the failing vertices.
const fs = require("fs");
const ear = require("rabbit-ear");

const graph = ear.graph.populate(JSON.parse(fs.readFileSync(process.argv[2], "utf8")));
process.stdout.write(JSON.stringify({
  kawasaki: ear.singleVertex.validateKawasaki(graph),
  maekawa: ear.singleVertex.validateMaekawa(graph),
}) + "\n");
