"""Match recordings (DESIGN.md §7): the writer, the indexed reader, the catalogue of files on
disk, the topics and the record types, side by side as the mcap library lays itself out."""
