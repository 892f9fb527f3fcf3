study: &a [x, *a]
