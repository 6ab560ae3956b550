"""Files: Q-table .npz and replay .json formats, typed JSON reading, atomic writes, bounded reads and the saves folder."""

#: How Q-table files end. Here, apart from the format's module, so a folder is listed without numpy.
QTABLE_SUFFIX = ".npz"
