"""Pictures of cut files a user has written: each layer's DXF drawn to PNG (``leaffab render``)."""
