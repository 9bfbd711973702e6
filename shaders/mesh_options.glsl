// The options mesh.frag is built with; ScenePass replaces this file per program
// (build_mesh_program). The embedded default: the environment SH.
#define PK_MESH_LIGHTING PK_LIGHTING_ENVIRONMENT
