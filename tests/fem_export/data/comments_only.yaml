# A sail description with nothing but comments.
# side: 150
