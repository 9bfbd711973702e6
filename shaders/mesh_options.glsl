// The options mesh.frag is built with; ScenePass replaces this file per program
// (build_mesh_program). The embedded default: the environment SH, no alpha mask, no textures.
#define PK_MESH_LIGHTING PK_LIGHTING_ENVIRONMENT
#define PK_MESH_ALPHA_MASK 0
#define PK_MESH_BASE_TEXTURE 0
#define PK_MESH_EMISSIVE_TEXTURE 0
