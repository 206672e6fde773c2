name: augmented
