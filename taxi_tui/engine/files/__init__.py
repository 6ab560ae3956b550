"""Files: Q-table .npz and replay .json formats, typed JSON reading, atomic writes, bounded reads and the saves folder."""
