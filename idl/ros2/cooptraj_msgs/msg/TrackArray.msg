MessageHeader header
TrackedObject[] tracks
