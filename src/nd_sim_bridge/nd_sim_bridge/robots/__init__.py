"""Robot descriptions owned by the project (URDF files and the tables they are generated from)."""
